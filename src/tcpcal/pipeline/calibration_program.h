// `tcpcal plan` as a library call: the planned trajectory (plan/calibration_plan.h), the TCP
// sigma its design predicts (plan/design_sigma.h), and the files that run it: poses.csv and the
// RAPID, KRL and URScript programs (controller/robot_program.h).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "tcpcal/calib/tcp_sample.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/controller/robot_program.h"
#include "tcpcal/dataset/pose_file.h"
#include "tcpcal/plan/calibration_plan.h"
#include "tcpcal/plan/design_sigma.h"
#include "tcpcal/rig/rig_design.h"
#include "tcpcal/util/field_name.h"
#include "tcpcal/util/status.h"

namespace tcpcal {

struct CalibrationProgram {
  CalibrationPlan plan;
  DesignSigma sigma;
  std::vector<RobotPose> rows;             // poses.csv's rows, in plan order
  std::vector<ProgramPose> program_poses;  // with controller joints when a robot planned it
};

// PlanCalibration then PredictDesignSigma at the nominal TCP. The planner's status when it
// fails (the start pose, rig or design: all the user's); kDegenerate "this design cannot
// calibrate: ..." when the design's sigma cannot be predicted, naming the fix for tilts alone
// without a known sensor pose (translations, or the stored cell).
StatusOr<CalibrationProgram> PlanCalibrationProgram(const StereoRig& rig, const Rigid3& start,
                                                    const CalibrationPlanOptions& plan_options,
                                                    const DesignSigmaOptions& sigma_options);

// The range in which a planned design is worth running; outside it `tcpcal plan` warns and
// writes nothing unless forced. The target's image diameter must be in the useful range of
// rig/rig_design.h (kMinUsefulTargetDiameterPx, kMaxUsefulTargetImageFraction: what
// `tcpcal rig design` checks before the parts are bought) in both images; the predicted 95 %
// radius at most kMaxUsefulTcp95RadiusMm, the error a careful manual 4-point calibration reaches
// (0.13 mm mean, 0.38 mm max, 0.5 mm accepted in practice).
inline constexpr double kMaxUsefulTcp95RadiusMm = 0.5;

// One reason a design is outside that range, with the fix that matches it.
struct ProgramConcern {
  std::string what;  // "the 6 mm target is 2.4 px across in the left image at 1354 mm"
  std::string fix;   // "a longer lens, the cameras closer, or a larger target (>= 21 mm)"
};

// The concerns about a planned program (empty: a useful design), for the target's image size at
// the start (each camera: fx * diameter / depth) and the predicted 95 % radius.
std::vector<ProgramConcern> ReviewCalibrationProgram(const StereoRig& rig,
                                                     const CalibrationProgram& program,
                                                     const ToolTarget& marker);

// The tilts a calibration plans by default: twice the paper's six. The TCP needs three, the
// paper used six; twelve make the fit absorb less of a robot's kinematic error, so that the
// misfit test tells a 0.1 mm / 0.01 deg per-joint error from the noise in about 96 % of simulated
// arms instead of 90 % (BENCHMARKS.md, "The design decides the misfit test's power"), at six
// more stops. `--orientations 6` plans the paper's design.
inline constexpr int kDefaultPlannedOrientations = 12;

// `tcpcal plan`'s settings as a user gives them (mm, degrees, counts, names; the flags of the CLI
// and the keyword arguments of tcpcal.plan), checked and turned into the options above by the
// To* functions below: every bad value is an InputError naming its field as the caller calls it
// (util/field_name.h), so the library's CHECKs never fire on user input.
struct CalibrationProgramRequest {
  int translations = 6;   // pure translations, >= 0
  double step_mm = 15.0;  // their step, > 0
  // tilts, >= 3 (1 or 2 leave the TCP along their axis undetermined)
  int orientations = kDefaultPlannedOrientations;
  double tilt_deg = 25.0;           // in (0, 90)
  std::vector<double> tcp_mm;       // the nominal TCP in the flange frame, X, Y, Z mm, finite
  std::string marker = "disk";      // disk or sphere
  double marker_diameter_mm = 0.0;  // >= 0; 0: 6 mm for a disk, 10 mm for a sphere
  double margin_px = 20.0;          // >= 0
  double max_facing_deg = 60.0;     // in (0, 90]
  double sigma_px = 0.1;            // > 0, the predicted sigma's noise model
  double robot_sigma_mm = kDefaultRobotSigmaMm;    // >= 0
  double robot_sigma_deg = kDefaultRobotSigmaDeg;  // >= 0
  // A check or re-calibration against a stored cell (cell.json): sensor_from_base is known and
  // only the TCP is estimated, so tilts alone suffice (3 of them, no translations).
  bool sensor_from_base_known = false;
  // The programs: NAME (a letter, then letters, digits or '_', at most 24), how each pose's
  // capture is signalled (operator, handshake or socket), with socket the server HOST:PORT
  // (empty: the default), the speed (> 0 mm/s) and settling time (>= 0 s).
  std::string name = "tcpcal_calib";
  std::string capture = "operator";
  std::string server;
  double speed_mm_s = 100.0;
  double settle_s = 0.5;
  // A verification trajectory (plan --verify) instead of the calibration's: verify_poses
  // reorientations (>= 3) within verify_max_deg (in (0, 90)) about tcp_mm, the TCP under test.
  bool verify = false;
  int verify_poses = 8;
  double verify_max_deg = 30.0;
};

// The planner's options (robot and up direction at their defaults). Throws InputError for a
// count, length or angle out of range, a tcp_mm that is not three finite numbers, an unknown
// marker.
CalibrationPlanOptions ToCalibrationPlanOptions(const CalibrationProgramRequest& request,
                                                const FieldName& name);
// The predicted sigma's noise model. Throws InputError for a sigma out of range.
DesignSigmaOptions ToDesignSigmaOptions(const CalibrationProgramRequest& request,
                                        const FieldName& name);
// The programs' options, with `header` as their comment line. Throws InputError for a bad
// name, speed, settling time, capture signal, or server (not HOST:PORT, a host of other
// characters than letters, digits, '.' and '-', a port outside 1..65535, or given without
// capture socket).
RobotProgramOptions ToRobotProgramOptions(const CalibrationProgramRequest& request,
                                          const std::string& header, const FieldName& name);
// The comment line every program starts with: "6 translations of 15.000 mm, 6 tilts of 25.000
// deg about the nominal TCP [0.000,0.000,165.000] mm; rig NAME". CHECKs three tcp_mm.
std::string CalibrationProgramHeader(const CalibrationProgramRequest& request,
                                     const std::string& rig_name);

// (file name, contents) of poses.csv (ABB convention), NAME.mod, NAME.src and NAME.script,
// NAME = options.name; all generated before any is written.
std::vector<std::pair<std::string, std::string>> CalibrationProgramFiles(
    const CalibrationProgram& program, const RobotProgramOptions& options);

// `tcpcal plan --verify`: the verification trajectory at one or two work points, each planned
// about its own start pose by PlanCalibration with plan_options.verification set (the first
// work point's poses v01.., the second's w01..; each checked for visibility as if the sensor
// had been placed for its start, and for reachability with a robot). The programs visit the
// first start, every pose in order, and return to it.
struct VerificationProgram {
  std::vector<CalibrationPlan> work_points;  // one per start
  std::vector<RobotPose> rows;               // poses.csv's rows, in program order
  std::vector<ProgramPose> program_poses;
};

// The planner's status naming the pose when a pose fails. CHECKs 1 or 2 starts and
// plan_options.verification set.
StatusOr<VerificationProgram> PlanVerificationProgram(const StereoRig& rig,
                                                      const std::vector<Rigid3>& starts,
                                                      const CalibrationPlanOptions& plan_options);

// The comment line of a verification program: "verification: 8 reorientations within 30.000
// deg about the TCP [0.000,0.000,165.000] mm at 1 work point; rig NAME".
std::string VerificationProgramHeader(const CalibrationProgramRequest& request, int work_points,
                                      const std::string& rig_name);

// poses.csv and the three programs, as CalibrationProgramFiles.
std::vector<std::pair<std::string, std::string>> VerificationProgramFiles(
    const VerificationProgram& program, const RobotProgramOptions& options);

}  // namespace tcpcal
