// The history record (dataset/history.h) a calibrate --cell, a re-calibration or a check
// appends: what it measured, against which tool, and its outcome.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "tcpcal/calib/tcp_estimate.h"
#include "tcpcal/dataset/cell_file.h"
#include "tcpcal/dataset/history.h"
#include "tcpcal/pipeline/check.h"
#include "tcpcal/pipeline/tip_verification.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

// How a calibration ended, as the record's status names it.
enum class CalibrationOutcome {
  kOk,          // "ok": the result was accepted
  kGateFailed,  // "failed": results written, marked failed by the quality gate
  kRefused,     // "refused": a re-calibration refused because the cell has moved
};
const char* CalibrationOutcomeName(CalibrationOutcome outcome);

// What was measured: a dataset folder (its DatasetDigestFiles) or measurement files.
struct HistoryInput {
  std::filesystem::path source;              // the folder or the measurement file; stored absolute
  std::filesystem::path dataset_dir;         // empty for measurement files
  std::vector<std::filesystem::path> files;  // measurement files (missing and empty skipped)
};

// The record of a calibration, nullopt when the estimate it would record failed. `cell` is the
// cell file a re-calibration was held against (nullptr for a full calibration): the command is
// then "recalibrate", the method "recalibration" and the deviation is from its stored TCP.
// A refused re-calibration records `fit_without_rejection`, the fit that showed the moved cell;
// otherwise `estimate` (the first method's).
std::optional<HistoryRecord> CalibrationHistoryRecord(
    const StatusOr<TcpEstimate>& estimate, const StatusOr<TcpEstimate>* fit_without_rejection,
    const CellFile* cell, const std::string& tool_name, CalibrationOutcome outcome,
    const HistoryInput& input, const std::string& time_utc);

// The record of a check: the current TCP, the deviation and its sigma, the tolerance and
// "pass" or "fail".
HistoryRecord CheckHistoryRecord(const ToolCheck& check, const CellFile& cell,
                                 const HistoryInput& input, const std::string& time_utc);

// The record of a verification (`tcpcal verify`): command and method "verify", tcp_mm the TCP
// the controller was told (zero when not given), sigma zero, deviation_mm the largest deviation
// of the tip from its mean position (the worst pose of the worst work point, sensor frame: its
// norm is the verification's max wander), the tolerance and "pass" or "fail".
HistoryRecord VerificationHistoryRecord(const TipVerification& verification,
                                        const std::string& tool_name, const Eigen::Vector3d& tcp_mm,
                                        const HistoryInput& input, const std::string& time_utc);

}  // namespace tcpcal
