#include "tcpcal/pipeline/history_record.h"

#include "tcpcal/util/check.h"

namespace tcpcal {
namespace {

std::string Digest(const HistoryInput& input) {
  return InputDigest(!input.dataset_dir.empty() ? DatasetDigestFiles(input.dataset_dir)
                                                : input.files);
}

}  // namespace

const char* CalibrationOutcomeName(CalibrationOutcome outcome) {
  switch (outcome) {
    case CalibrationOutcome::kOk:
      return "ok";
    case CalibrationOutcome::kGateFailed:
      return "failed";
    case CalibrationOutcome::kRefused:
      return "refused";
  }
  return "ok";
}

std::optional<HistoryRecord> CalibrationHistoryRecord(
    const StatusOr<TcpEstimate>& estimate, const StatusOr<TcpEstimate>* fit_without_rejection,
    const CellFile* cell, const std::string& tool_name, CalibrationOutcome outcome,
    const HistoryInput& input, const std::string& time_utc) {
  TCPCAL_CHECK_MSG(outcome != CalibrationOutcome::kRefused || fit_without_rejection != nullptr,
                   "a refused re-calibration records the fit without rejection");
  const StatusOr<TcpEstimate>& result =
      outcome == CalibrationOutcome::kRefused ? *fit_without_rejection : estimate;
  if (!result.ok()) return std::nullopt;
  const TcpEstimate& e = *result;
  HistoryRecord r;
  r.time_utc = time_utc;
  r.command = cell ? "recalibrate" : "calibrate";
  r.tool = tool_name;
  r.method = cell ? "recalibration" : TcpMethodName(e.method);
  r.tcp_mm = e.tcp_in_flange;
  r.tcp_sigma_mm = e.tcp_sigma_mm;
  if (cell) r.deviation_mm = e.tcp_in_flange - cell->tool.flange_from_tool.translation;
  r.status = CalibrationOutcomeName(outcome);
  r.input = std::filesystem::absolute(input.source).string();
  r.input_digest = Digest(input);
  return r;
}

HistoryRecord CheckHistoryRecord(const ToolCheck& check, const CellFile& cell,
                                 const HistoryInput& input, const std::string& time_utc) {
  HistoryRecord r;
  r.time_utc = time_utc;
  r.command = "check";
  r.tool = cell.tool.name;
  r.method = "check";
  r.tcp_mm = check.tcp.current_tcp_mm;
  r.tcp_sigma_mm = check.tcp.sigma_mm;
  r.deviation_mm = check.tcp.deviation_mm;
  r.tolerance_mm = check.tolerance_mm;
  r.status = check.passed ? "pass" : "fail";
  r.input = std::filesystem::absolute(input.source).string();
  r.input_digest = Digest(input);
  return r;
}

HistoryRecord VerificationHistoryRecord(const TipVerification& verification,
                                        const std::string& tool_name, const Eigen::Vector3d& tcp_mm,
                                        const HistoryInput& input, const std::string& time_utc) {
  HistoryRecord r;
  r.time_utc = time_utc;
  r.command = "verify";
  r.tool = tool_name;
  r.method = "verify";
  r.tcp_mm = tcp_mm;
  Eigen::Vector3d worst = Eigen::Vector3d::Zero();
  for (const WorkPointWander& w : verification.work_points) {
    for (const TipWanderPose& p : w.wander.poses) {
      if (p.deviation_mm > worst.norm()) worst = p.deviation_in_sensor_mm;
    }
  }
  r.deviation_mm = worst;
  r.tolerance_mm = verification.tolerance_mm;
  r.status = verification.passed ? "pass" : "fail";
  r.input = std::filesystem::absolute(input.source).string();
  r.input_digest = Digest(input);
  return r;
}

}  // namespace tcpcal
