#include "tcpcal/pipeline/calibration_program.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <optional>

#include "tcpcal/util/check.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/number_format.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

bool IsProgramName(const std::string& name) {
  return !name.empty() && name.size() <= 24 &&
         std::isalpha(static_cast<unsigned char>(name[0])) != 0 &&
         name.find_first_not_of(
             "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTU"
             "VWXYZ0123456789_") == std::string::npos;
}

// HOST:PORT of tcpcal serve into the options.
void SetServer(const std::string& server, const FieldName& name, RobotProgramOptions* p) {
  const size_t colon = server.rfind(':');
  RequireField(colon != std::string::npos && colon > 0, name, "server",
               "expected HOST:PORT (the address and port of tcpcal serve), got '" + server + "'");
  p->server_host = server.substr(0, colon);
  RequireField(
      p->server_host.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                       "0123456789.-") == std::string::npos,
      name, "server", "host '" + p->server_host + "': letters, digits, '.', '-' only");
  const std::string port = server.substr(colon + 1);
  RequireField(!port.empty() && port.size() <= 5 &&
                   port.find_first_not_of("0123456789") == std::string::npos &&
                   std::stoi(port) >= 1 && std::stoi(port) <= 65535,
               name, "server", "port '" + port + "': expected 1..65535");
  p->server_port = std::stoi(port);
}

// The plan's poses as poses.csv rows and program poses (with controller joints when a robot
// planned them), appended.
void AppendProgramPoses(const CalibrationPlan& plan, const SerialChain* robot,
                        std::vector<RobotPose>* rows, std::vector<ProgramPose>* program_poses) {
  for (const TrajectoryPose& pose : plan.poses) {
    RobotPose row;
    row.id = pose.id;
    row.base_from_flange = pose.base_from_flange;
    row.kind = pose.kind;
    rows->push_back(row);
    std::optional<Joints> q_controller;
    if (robot) q_controller = robot->ControllerFromSerialJoints(pose.q_serial);
    program_poses->push_back({pose.id, pose.base_from_flange, q_controller});
  }
}

// poses.csv and the programs that visit `poses` from `start`.
std::vector<std::pair<std::string, std::string>> ProgramFiles(const Rigid3& start,
                                                              const std::vector<RobotPose>& rows,
                                                              const std::vector<ProgramPose>& poses,
                                                              const RobotProgramOptions& options) {
  return {{"poses.csv", FormatPoseCsv(rows, PoseConvention::kAbb)},
          {options.name + ".mod", FormatRapidModule(start, poses, options)},
          {options.name + ".src", FormatKrlProgram(start, poses, options)},
          {options.name + ".script", FormatUrScript(start, poses, options)}};
}

}  // namespace

CalibrationPlanOptions ToCalibrationPlanOptions(const CalibrationProgramRequest& r,
                                                const FieldName& name) {
  RequireField(r.translations >= 0, name, "translations", "must be >= 0");
  RequireField(r.orientations >= 3, name, "orientations",
               "must be >= 3: the tilts must turn about at least two different lines (1 or 2 "
               "tilts leave the TCP along their axis undetermined)");
  RequireField(std::isfinite(r.step_mm) && r.step_mm > 0, name, "step_mm", "must be > 0 mm");
  RequireField(std::isfinite(r.tilt_deg) && r.tilt_deg > 0 && r.tilt_deg < 90, name, "tilt_deg",
               "must be in (0, 90) deg");
  RequireField(std::isfinite(r.margin_px) && r.margin_px >= 0, name, "margin_px",
               "must be >= 0 px");
  RequireField(std::isfinite(r.max_facing_deg) && r.max_facing_deg > 0 && r.max_facing_deg <= 90,
               name, "max_facing_deg", "must be in (0, 90] deg");
  RequireField(r.tcp_mm.size() == 3 && std::isfinite(r.tcp_mm[0]) && std::isfinite(r.tcp_mm[1]) &&
                   std::isfinite(r.tcp_mm[2]),
               name, "tcp_mm", "expected X,Y,Z in mm (the nominal TCP in the flange frame)");
  RequireField(std::isfinite(r.marker_diameter_mm) && r.marker_diameter_mm >= 0, name,
               "marker_diameter_mm", "must be > 0 mm");
  CalibrationPlanOptions p;
  if (r.verify) {
    RequireField(r.verify_poses >= 3, name, "verify_poses", "must be >= 3");
    RequireField(std::isfinite(r.verify_max_deg) && r.verify_max_deg > 0 && r.verify_max_deg < 90,
                 name, "verify_max_deg", "must be in (0, 90) deg");
    p.verification = VerificationTrajectoryOptions{.num_poses = r.verify_poses,
                                                   .max_tilt_rad = r.verify_max_deg * kDegToRad};
  }
  p.trajectory.num_translations = r.translations;
  p.trajectory.translation_step_mm = r.step_mm;
  p.trajectory.num_orientations = r.orientations;
  p.trajectory.tilt_rad = r.tilt_deg * kDegToRad;
  p.trajectory.nominal_flange_from_tool =
      Rigid3::Translation(Eigen::Vector3d(r.tcp_mm[0], r.tcp_mm[1], r.tcp_mm[2]));
  p.trajectory.image_margin_px = r.margin_px;
  p.trajectory.max_facing_angle_rad = r.max_facing_deg * kDegToRad;
  if (r.marker == "disk") {
    p.marker.type = TargetType::kDisk;
    p.marker.diameter_mm = r.marker_diameter_mm > 0 ? r.marker_diameter_mm : 6.0;
  } else if (r.marker == "sphere") {
    p.marker.type = TargetType::kSphere;
    p.marker.diameter_mm = r.marker_diameter_mm > 0 ? r.marker_diameter_mm : 10.0;
  } else {
    throw InputError(name("marker") + ": expected disk or sphere, got '" + r.marker + "'");
  }
  return p;
}

DesignSigmaOptions ToDesignSigmaOptions(const CalibrationProgramRequest& r, const FieldName& name) {
  RequireField(std::isfinite(r.sigma_px) && r.sigma_px > 0, name, "sigma_px", "must be > 0 px");
  RequireField(std::isfinite(r.robot_sigma_mm) && r.robot_sigma_mm >= 0, name, "robot_sigma_mm",
               "must be >= 0 mm");
  RequireField(std::isfinite(r.robot_sigma_deg) && r.robot_sigma_deg >= 0, name, "robot_sigma_deg",
               "must be >= 0 deg");
  return {.sigma_px = r.sigma_px,
          .robot_sigma_mm = r.robot_sigma_mm,
          .robot_sigma_deg = r.robot_sigma_deg,
          .sensor_from_base_known = r.sensor_from_base_known};
}

RobotProgramOptions ToRobotProgramOptions(const CalibrationProgramRequest& r,
                                          const std::string& header, const FieldName& name) {
  RobotProgramOptions p;
  RequireField(IsProgramName(r.name), name, "name",
               "'" + r.name + "' must be a letter, then letters, digits or '_', at most 24");
  RequireField(std::isfinite(r.speed_mm_s) && r.speed_mm_s > 0, name, "speed_mm_s",
               "must be > 0 mm/s");
  RequireField(std::isfinite(r.settle_s) && r.settle_s >= 0, name, "settle_s", "must be >= 0 s");
  const std::optional<CaptureSignal> capture = ParseCaptureSignal(r.capture);
  RequireField(capture.has_value(), name, "capture",
               "expected operator, handshake or socket, got '" + r.capture + "'");
  if (!r.server.empty()) SetServer(r.server, name, &p);
  RequireField(r.server.empty() || *capture == CaptureSignal::kSocket, name, "server",
               "needs " + name("capture") + " socket");
  p.name = r.name;
  p.speed_mm_s = r.speed_mm_s;
  p.settle_s = r.settle_s;
  p.capture = *capture;
  p.header_comments = {header};
  return p;
}

std::string CalibrationProgramHeader(const CalibrationProgramRequest& r,
                                     const std::string& rig_name) {
  TCPCAL_CHECK(r.tcp_mm.size() == 3);
  return std::to_string(r.translations) + " translations of " + FormatFixed(r.step_mm, 3) +
         " mm, " + std::to_string(r.orientations) + " tilts of " + FormatFixed(r.tilt_deg, 3) +
         " deg about the nominal TCP [" + FormatFixed(r.tcp_mm[0], 3) + "," +
         FormatFixed(r.tcp_mm[1], 3) + "," + FormatFixed(r.tcp_mm[2], 3) + "] mm; rig " + rig_name;
}

StatusOr<CalibrationProgram> PlanCalibrationProgram(const StereoRig& rig, const Rigid3& start,
                                                    const CalibrationPlanOptions& plan_options,
                                                    const DesignSigmaOptions& sigma_options) {
  StatusOr<CalibrationPlan> plan = PlanCalibration(rig, start, plan_options);
  if (!plan.ok()) return plan.status();
  CalibrationProgram out;
  out.plan = std::move(plan).value();
  std::vector<Rigid3> flanges;
  for (const TrajectoryPose& pose : out.plan.poses) flanges.push_back(pose.base_from_flange);
  StatusOr<DesignSigma> sigma = PredictDesignSigma(
      rig, flanges, out.plan.assumed_sensor_from_base,
      plan_options.trajectory.nominal_flange_from_tool.translation, sigma_options);
  if (!sigma.ok()) {
    bool any_translation = false;
    for (const TrajectoryPose& pose : out.plan.poses)
      any_translation = any_translation || pose.kind == PoseKind::kTranslation;
    // The design of a check or re-calibration, planned as a first calibration: the fix is the
    // stored cell, not more tilts.
    const std::string fix =
        !any_translation && !sigma_options.sensor_from_base_known
            ? ": tilts alone cannot tell where the sensor is; add pure translations for a first "
              "calibration, or plan a check or re-calibration against the stored cell of an "
              "earlier one (its sensor pose known)"
            : "";
    return Status(StatusCode::kDegenerate,
                  "this design cannot calibrate: " + sigma.status().message() + fix);
  }
  out.sigma = *sigma;
  AppendProgramPoses(out.plan, plan_options.robot, &out.rows, &out.program_poses);
  return out;
}

StatusOr<VerificationProgram> PlanVerificationProgram(const StereoRig& rig,
                                                      const std::vector<Rigid3>& starts,
                                                      const CalibrationPlanOptions& plan_options) {
  TCPCAL_CHECK(starts.size() == 1 || starts.size() == 2);
  TCPCAL_CHECK(plan_options.verification.has_value());
  VerificationProgram out;
  for (size_t k = 0; k < starts.size(); ++k) {
    CalibrationPlanOptions options = plan_options;
    options.verification_id_prefix = k == 0 ? 'v' : 'w';
    StatusOr<CalibrationPlan> plan = PlanCalibration(rig, starts[k], options);
    if (!plan.ok()) {
      if (k == 0) return plan.status();
      return Status(plan.status().code(), "second work point: " + plan.status().message());
    }
    AppendProgramPoses(*plan, plan_options.robot, &out.rows, &out.program_poses);
    out.work_points.push_back(std::move(plan).value());
  }
  return out;
}

std::string VerificationProgramHeader(const CalibrationProgramRequest& r, int work_points,
                                      const std::string& rig_name) {
  TCPCAL_CHECK(r.tcp_mm.size() == 3);
  return "verification: " + std::to_string(r.verify_poses) + " reorientations within " +
         FormatFixed(r.verify_max_deg, 3) + " deg about the TCP [" + FormatFixed(r.tcp_mm[0], 3) +
         "," + FormatFixed(r.tcp_mm[1], 3) + "," + FormatFixed(r.tcp_mm[2], 3) + "] mm at " +
         std::to_string(work_points) + (work_points == 1 ? " work point" : " work points") +
         "; rig " + rig_name;
}

std::vector<std::pair<std::string, std::string>> VerificationProgramFiles(
    const VerificationProgram& program, const RobotProgramOptions& options) {
  return ProgramFiles(program.work_points.front().start_base_from_flange, program.rows,
                      program.program_poses, options);
}

std::vector<std::pair<std::string, std::string>> CalibrationProgramFiles(
    const CalibrationProgram& program, const RobotProgramOptions& options) {
  return ProgramFiles(program.plan.start_base_from_flange, program.rows, program.program_poses,
                      options);
}

std::vector<ProgramConcern> ReviewCalibrationProgram(const StereoRig& rig,
                                                     const CalibrationProgram& program,
                                                     const ToolTarget& marker) {
  std::vector<ProgramConcern> concerns;
  const Eigen::Vector3d p_in_left = program.plan.tcp_in_sensor_at_start;
  const Eigen::Vector3d p_in_right = rig.right_from_left * p_in_left;
  const std::string target = "the " + FormatSignificant(marker.diameter_mm, 3) + " mm target is ";
  for (int k = 0; k < 2; ++k) {
    const Camera& camera = k == 0 ? rig.left : rig.right;
    const double depth_mm = (k == 0 ? p_in_left : p_in_right).z();
    if (!(depth_mm > 0.0)) continue;
    const double f_px = 0.5 * (camera.fx + camera.fy);
    const double across_px = f_px * marker.diameter_mm / depth_mm;
    const std::string where = " across in the " + std::string(k == 0 ? "left" : "right") +
                              " image at " + FormatFixed(depth_mm, 0) + " mm";
    if (across_px < kMinUsefulTargetDiameterPx) {
      const double needed_mm = kMinUsefulTargetDiameterPx * depth_mm / f_px;
      concerns.push_back(
          {target + FormatFixed(across_px, 1) + " px" + where + ", below the " +
               FormatFixed(kMinUsefulTargetDiameterPx, 0) + " px its centre needs",
           "a larger target (at least " + FormatFixed(std::ceil(needed_mm), 0) +
               " mm here), a longer lens, or the cameras closer (at most " +
               FormatFixed(f_px * marker.diameter_mm / kMinUsefulTargetDiameterPx, 0) +
               " mm for this target)"});
    } else if (camera.HasImageSize() &&
               across_px > kMaxUsefulTargetImageFraction * std::min(camera.width, camera.height)) {
      concerns.push_back({target + FormatFixed(across_px, 0) + " px" + where + ", more than " +
                              FormatSignificant(kMaxUsefulTargetImageFraction, 2) +
                              " of the image's shorter side",
                          "a smaller target, a shorter lens, or the cameras farther away"});
    }
  }
  if (program.sigma.tcp_95_radius_mm > kMaxUsefulTcp95RadiusMm) {
    concerns.push_back(
        {"the predicted 95 % radius is " + FormatFixed(program.sigma.tcp_95_radius_mm, 3) +
             " mm, above the " + FormatFixed(kMaxUsefulTcp95RadiusMm, 1) +
             " mm a careful manual 4-point calibration reaches",
         concerns.empty()
             ? "more or larger tilts and translations, or a rig with a longer baseline "
               "or a closer working distance"
             : "the fixes above (the target's image size limits the precision)"});
  }
  return concerns;
}

}  // namespace tcpcal
