// The verdicts on `tcpcal calibrate`'s result as the outputs word them: the --max-sigma-mm gate
// (pipeline/calibration_methods.h) and the misfit scale (pipeline/misfit_verdict.h): the verdict
// on the run's samples, its JSON (`misfit`), and the ranked causes of a gross misfit with each
// fix worded as the flag or file change that makes it.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>

#include "calibrate_output.h"
#include "tcpcal/pipeline/misfit_verdict.h"
#include "tcpcal/report/calibration_report.h"

namespace tcpcal::cli {

// The quality gate (TcpSigmaGate with --max-sigma-mm) as the outputs word it; nullopt without
// the flag.
std::optional<QualityGateResult> Gate(const CalibrateOptionsCli& cli, const TcpEstimate& e);

// JudgeMisfit on the samples the run's first method was fitted to, with the pose format the
// poses were read in.
MisfitVerdict JudgeRunMisfit(const CalibrationRun& run, const CalibrateOptionsCli& cli);

// `misfit`: level, factor, gross_limit, rms, unit, causes [{cause, fix[, pose_format]}] (gross
// only, most likely first).
nlohmann::ordered_json MisfitJson(const MisfitVerdict& verdict, const CalibrationRun& run);

// BetterPoseReadings on the run's samples: the likely cause of a refused or failed solve, as
// "but the likely cause is the pose file: ...: FIX" lines (empty when no other reading fits
// better).
std::string BetterReadingsText(const CalibrationRun& run, const CalibrateOptionsCli& cli);

// The one-line verdict of a gross misfit ("the residuals are 54 times the noise model ...").
std::string GrossMisfitLine(const MisfitVerdict& verdict);
// The ranked causes, one numbered line each, ending in the fix.
std::string MisfitCausesText(const MisfitVerdict& verdict, const CalibrationRun& run);

}  // namespace tcpcal::cli
