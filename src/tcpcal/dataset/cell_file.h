// cell.json: what a full calibration knows about a cell, kept for the after-collision workflow:
// the stereo rig, sensor_from_base with its covariance, and the tool. With it a
// later `tcpcal calibrate DIR --cell cell.json` re-calibrates the tool from a few orientation
// poses (the sensor and base held fixed, RecalibrateTcp) and `tcpcal check` compares the current
// TCP with the stored one. Format: docs/formats.md "cell.json".
//
// The rig is stored inline as numbers (not as a path to rig.yaml): the cell file alone must
// describe the cell that its sensor_from_base belongs to, even when the dataset folder it came
// from is gone or its rig.yaml is re-calibrated. Numbers are written as the shortest text that
// reads back to the same double (nlohmann::json), so a round trip is exact.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>

#include "tcpcal/calib/cramer_rao_bound.h"
#include "tcpcal/calib/recalibration.h"
#include "tcpcal/calib/tcp_estimate.h"
#include "tcpcal/calib/tool_frame.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/geometry/rigid3.h"

namespace tcpcal {

inline constexpr int kCellFileVersion = 1;

struct CellTool {
  std::string name = "tool";
  Rigid3 flange_from_tool;  // translation = the TCP in the flange frame, mm
  Eigen::Matrix3d tcp_covariance_mm2 = Eigen::Matrix3d::Zero();
  // Covariance of (sensor_from_base dtheta rad, T0 mm) with the TCP (mm): rows 0..5 of the
  // calibration's 9x9 covariance, columns 6..8; after a re-calibration its
  // RecalibrationCellTcpCovariance (calib/tcp_deviation.h), so a check counts the cell once.
  Eigen::Matrix<double, 6, 3> cell_tcp_covariance = Eigen::Matrix<double, 6, 3>::Zero();
  // What of the tool's orientation was calibrated (several targets): "position" (the
  // TCP only; flange_from_tool's rotation is the identity and means nothing), "axis" (collinear
  // targets: the direction axis_in_tool is calibrated, the turn about it is convention) or
  // "full". With "axis" or "full", flange_from_tool_covariance is the estimate's 6x6 (phi rad
  // in the tool frame, then T mm; tool_frame.h).
  std::string frame = "position";
  Eigen::Vector3d axis_in_tool = Eigen::Vector3d::UnitZ();
  Matrix6d flange_from_tool_covariance = Matrix6d::Zero();
  // The user's tool-frame convention the outputs apply (--tool-z-from/--tool-x-toward target
  // ids; empty: the declared frame), kept so a later check prints tool data in the same frame.
  std::string z_from, x_toward;
  std::string method = "ml";   // TcpMethodName, or "recalibration"
  std::string calibrated_utc;  // ISO 8601, e.g. 2026-12-14T06:00:00Z
  std::string input;           // the dataset folder or measurement file it came from
};

struct CellFile {
  std::optional<StereoRig> rig;  // nullopt for a calibration from 3-D points
  Rigid3 sensor_from_base;
  // Covariance of sensor_from_base: dtheta (rad, right perturbation R0 * Exp(dtheta)) then T0
  // (mm), the order of tcp_estimate.h.
  Matrix6d sensor_from_base_covariance = Matrix6d::Zero();
  std::string created_utc;  // when the full calibration that placed the cell ran
  CellTool tool;

  KnownCell Known() const;  // for RecalibrateTcp
  // The stored calibration as an estimate (sensor_from_base, TCP, 9x9 covariance) for CheckTcp.
  TcpEstimate Estimate() const;
};

// A cell file from a full calibration (the estimate must not have sensor_from_base fixed).
CellFile MakeCellFile(const TcpEstimate& estimate, const std::optional<StereoRig>& rig,
                      const std::string& tool_name, const std::string& input,
                      const std::string& utc);

// Stores a tool-frame estimate's orientation in the tool (frame, axis, flange_from_tool with
// its rotation, the 6x6 covariance); the TCP parts stay as the TcpEstimate put them.
void SetToolFrame(const ToolFrameEstimate& frame, CellTool* tool);

std::string FormatCellJson(const CellFile& cell);
// Throws InputError "FILE: key KEY: WHAT" for malformed JSON, a missing or mistyped key, a
// wrong format/version, a non-unit quaternion or a covariance that is not symmetric and positive
// semi-definite.
CellFile ParseCellJson(const std::string& text, const std::string& file);

CellFile ReadCellFile(const std::filesystem::path& path);
// Atomically (util/atomic_file.h).
void WriteCellFile(const CellFile& cell, const std::filesystem::path& path);

}  // namespace tcpcal
