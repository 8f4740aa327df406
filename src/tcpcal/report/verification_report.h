// The HTML report of a verification (`tcpcal verify --report FILE.html`): the PASS/FAIL banner,
// per work point the tip's wander (RMS, max, along the tool axis) against the tolerance, a bar
// chart of every pose's deviation from the tip's mean position with the tolerance as the
// reference line, and the per-pose table (deviation in the sensor frame, its norm, along the
// tool axis). Self-contained, well-formed XHTML like the calibration report; all text escaped.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "tcpcal/pipeline/tip_verification.h"

namespace tcpcal {

struct VerificationReportInput {
  std::string source;                     // the dataset folder or measurement file
  std::string tool;                       // the tool's name; empty: not named
  std::optional<Eigen::Vector3d> tcp_mm;  // the TCP the controller was told, when known
  std::string time_utc;                   // when it was verified
};

std::string VerificationReportHtml(const TipVerification& verification,
                                   const VerificationReportInput& input);

}  // namespace tcpcal
