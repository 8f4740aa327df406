#include "tcpcal/pipeline/cell_update.h"

#include <algorithm>

#include "tcpcal/calib/tcp_deviation.h"
#include "tcpcal/util/check.h"

namespace tcpcal {

StatusOr<CellUpdate> UpdateCell(const std::optional<CellFile>& existing,
                                const CellUpdateInputs& in) {
  TCPCAL_CHECK(in.estimate != nullptr);
  if (!in.estimate->ok())
    return Status(StatusCode::kFailedCheck,
                  "the calibration failed: " + in.estimate->status().message());
  if (!in.gate_passed) return Status(StatusCode::kFailedCheck, "the quality gate failed");
  const TcpEstimate& e = **in.estimate;
  CellUpdate out;
  if (!existing) {
    out.created = true;
    out.cell = MakeCellFile(e, in.rig, in.tool_name, in.input, in.utc);
    if (in.tool_frame) {
      SetToolFrame(*in.tool_frame, &out.cell.tool);
      out.cell.tool.z_from = in.z_from;
      out.cell.tool.x_toward = in.x_toward;
    }
    return out;
  }
  TCPCAL_CHECK_MSG(in.movement.has_value(), "a re-calibration needs its moved-cell test");
  if (CellHasMoved(*in.movement))
    return Status(StatusCode::kFailedCheck, "the sensor or the robot base has moved");
  CellFile& cell = out.cell;
  cell = *existing;
  cell.tool.name = in.tool_name;
  cell.tool.flange_from_tool = Rigid3::Translation(e.tcp_in_flange);
  cell.tool.tcp_covariance_mm2 = e.tcp_covariance_mm2;
  std::vector<PointSample> used;
  for (const PointSample& p : in.recalibration_points) {
    if (std::find(e.poses_used.begin(), e.poses_used.end(), p.id) != e.poses_used.end())
      used.push_back(p);
  }
  cell.tool.cell_tcp_covariance.setZero();
  if (!used.empty()) {
    cell.tool.cell_tcp_covariance = RecalibrationCellTcpCovariance(
        used, cell.sensor_from_base, e.tcp_in_flange, cell.sensor_from_base_covariance, in.noise);
  }
  if (in.tool_frame) {
    SetToolFrame(*in.tool_frame, &cell.tool);
    if (!in.z_from.empty() || !in.x_toward.empty()) {
      cell.tool.z_from = in.z_from;
      cell.tool.x_toward = in.x_toward;
    }
  } else if (cell.tool.frame != "position") {
    cell.tool.frame = "position";
    cell.tool.flange_from_tool.rotation = Eigen::Quaterniond::Identity();
    cell.tool.flange_from_tool_covariance.setZero();
    out.orientation_dropped = true;
  }
  cell.tool.method = "recalibration";
  cell.tool.calibrated_utc = in.utc;
  cell.tool.input = in.input;
  return out;
}

}  // namespace tcpcal
