// tcpcal contact: the contact (4-point / pivot) TCP method from touch-up poses of one fixed
// point, with RANSAC outlier rejection (threshold from the data unless given); the baseline the
// camera method is compared with. Rejections are summarised in one line; --json lists them all.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_format.h"
#include "subcommand.h"
#include "tcpcal/calib/pivot_calibration.h"
#include "tcpcal/dataset/pose_file.h"
#include "tcpcal/util/input_error.h"

namespace tcpcal::cli {
namespace {

struct ContactOptionsCli {
  std::string poses_path;
  std::string pose_format = "abb";
  double inlier_threshold_mm = PivotCalibrationOptions{}.inlier_threshold_mm;
  uint64_t seed = PivotCalibrationOptions{}.seed;
  bool no_ransac = false;
  bool json = false;
};

int RunContact(const ContactOptionsCli& cli) {
  // 0 is the default: the threshold then comes from the data.
  if (!(std::isfinite(cli.inlier_threshold_mm) && cli.inlier_threshold_mm >= 0.0))
    throw InputError("--inlier-threshold-mm: must be a positive number of mm (or 0: automatic)");
  const PoseFileFormat format = ParsePoseFileFormat(cli.pose_format, "--pose-format");
  std::vector<TouchUpPose> poses;
  for (const RobotPose& p : ReadPoseFile(cli.poses_path, format))
    poses.push_back({p.id, p.base_from_flange});
  PivotCalibrationOptions options;
  options.inlier_threshold_mm = cli.inlier_threshold_mm;
  options.seed = cli.seed;
  options.use_ransac = !cli.no_ransac;
  const StatusOr<PivotCalibration> result = CalibratePivot(poses, options);
  if (!result.ok()) {
    const bool refused = result.status().code() == StatusCode::kDegenerate ||
                         result.status().code() == StatusCode::kInvalidArgument;
    std::cerr << "tcpcal: contact calibration " << (refused ? "refused" : "failed") << ": "
              << result.status().ToString() << "\n";
    return refused ? 2 : 1;
  }
  const PivotCalibration& c = *result;
  if (cli.json) {
    nlohmann::json j;
    j["tcp_mm"] = {c.tcp_in_flange.x(), c.tcp_in_flange.y(), c.tcp_in_flange.z()};
    j["tcp_sigma_mm"] = {c.tcp_sigma_mm.x(), c.tcp_sigma_mm.y(), c.tcp_sigma_mm.z()};
    j["tcp_95_radius_mm"] = c.tcp_95_radius_mm;
    j["fixed_point_mm"] = {c.fixed_point_in_base.x(), c.fixed_point_in_base.y(),
                           c.fixed_point_in_base.z()};
    j["rms_mm"] = c.rms_mm;
    j["max_mm"] = c.max_mm;
    j["orientation_spread_deg"] = c.orientation_spread_deg;
    j["inlier_threshold_mm"] = c.inlier_threshold_mm;
    j["poses_used"] = c.poses_used.size();
    j["rejected_poses"] = c.rejected_poses;
    j["warnings"] = c.warnings;
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << "tcp_mm (flange frame):   " << Vec(c.tcp_in_flange, 4) << "\n"
            << "tcp_sigma_mm:            " << Vec(c.tcp_sigma_mm, 4) << "  (from the residuals)\n"
            << "tcp_95_radius_mm:        " << FormatFixed(c.tcp_95_radius_mm, 4) << "\n"
            << "fixed_point_mm (base):   " << Vec(c.fixed_point_in_base, 4) << "\n"
            << "residual rms / max:      " << FormatFixed(c.rms_mm, 4) << " / "
            << FormatFixed(c.max_mm, 4) << " mm over " << c.poses_used.size()
            << " touch-ups, orientation spread " << FormatFixed(c.orientation_spread_deg, 1)
            << " deg\n";
  if (c.inlier_threshold_mm > 0.0) {
    std::cout << "inlier threshold:        " << FormatFixed(c.inlier_threshold_mm, 3) << " mm"
              << (c.inlier_threshold_automatic
                      ? " (from the data: " + FormatFixed(kPivotAutoThresholdFactor, 1) +
                            " x the residuals' robust sigma " + FormatFixed(c.robust_sigma_mm, 3) +
                            " mm)"
                      : std::string(" (--inlier-threshold-mm)"))
              << ", " << c.rejected_poses.size() << " rejected\n";
  }
  for (const std::string& w : c.warnings) std::cout << "warning: " << w << "\n";
  return 0;
}

void RegisterContact(CLI::App& app, RunFn& run) {
  auto o = std::make_shared<ContactOptionsCli>();
  CLI::App* cmd = app.add_subcommand(
      "contact", "TCP by the contact (4-point / pivot) method: touch-up poses of one fixed point");
  cmd->add_option("--poses", o->poses_path, "touch-up pose file (flange poses, base frame)")
      ->required();
  cmd->add_option("--pose-format", o->pose_format,
                  "abb (id,x_mm,y_mm,z_mm,q1..q4), kuka, fanuc, yaskawa, ur, or their -text forms")
      ->capture_default_str();
  cmd->add_option("--inlier-threshold-mm", o->inlier_threshold_mm,
                  "RANSAC: a touch-up is an inlier within this distance of the fixed point, mm "
                  "(default 0: from the data, 4 robust sigmas of a first fit's residuals, at "
                  "least 0.05 mm)");
  cmd->add_option("--seed", o->seed, "RANSAC random seed (results are reproducible)")
      ->capture_default_str();
  cmd->add_flag("--no-ransac", o->no_ransac, "use every touch-up (no outlier rejection)");
  cmd->add_flag("--json", o->json,
                "print JSON: tcp_mm, fixed_point_mm, rms_mm, max_mm, rejected_poses, ...");
  cmd->callback([o, &run] { run = [o] { return RunContact(*o); }; });
}

}  // namespace

TCPCAL_SUBCOMMAND("contact", RegisterContact);

}  // namespace tcpcal::cli
