// tcpcal detect: the sub-pixel centre of the circular target in each image, and, when the
// camera is known, where the target's true centre is (the perspective-bias correction) and how
// large that bias is. Per-file failures are reported and the other files still processed;
// the exit status is 2 if any file failed.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "cli_format.h"
#include "number_list.h"
#include "rig_flags.h"
#include "subcommand.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/dataset/json_values.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/units.h"
#include "tcpcal/vision/circle_pose.h"
#include "tcpcal/vision/image_file.h"
#include "tcpcal/vision/target_detector.h"

namespace tcpcal::cli {
namespace {

struct DetectOptionsCli {
  std::vector<std::string> images;
  std::string preset;
  std::string rig_path;
  std::string extrinsics_path;
  std::string camera = "left";
  double marker_diameter_mm = 0.0;
  std::optional<double> tilt_deg;
  std::string normal;  // "NX,NY,NZ" in the camera frame
  bool dark = false;
  bool sphere = false;
  bool adaptive = false;
  std::string roi;  // "X,Y,W,H"
  bool json = false;
};

std::string Px(const Eigen::Vector2d& p, int decimals = 3) {
  return "(" + FormatFixed(p.x(), decimals) + ", " + FormatFixed(p.y(), decimals) + ")";
}

nlohmann::json Json2(const Eigen::Vector2d& v) { return {v.x(), v.y()}; }
struct Setup {
  std::optional<Camera> camera;
  TargetDetectorOptions detector;
  std::optional<Eigen::Vector3d> normal_in_cam;
};

Setup Prepare(const DetectOptionsCli& cli) {
  Setup s;
  const bool has_rig = !cli.rig_path.empty() || !cli.preset.empty();
  if (has_rig) {
    const StereoRig rig = SelectStereoRig(cli.preset, cli.rig_path, cli.extrinsics_path);
    if (cli.camera != "left" && cli.camera != "right") {
      throw InputError("--camera: expected left or right, got '" + cli.camera + "'");
    }
    s.camera = cli.camera == "left" ? rig.left : rig.right;
  }
  if (!(cli.marker_diameter_mm >= 0.0 && std::isfinite(cli.marker_diameter_mm))) {
    throw InputError("--marker-diameter-mm: must be a positive length in mm");
  }
  if (cli.tilt_deg) {
    if (!(std::abs(*cli.tilt_deg) < 90.0)) {
      throw InputError("--tilt-deg: must be within (-90, 90) degrees, got " +
                       FormatFixed(*cli.tilt_deg, 3));
    }
    if (!s.camera || cli.marker_diameter_mm <= 0.0 || cli.sphere) {
      throw InputError(
          "--tilt-deg: needs --rig/--preset and --marker-diameter-mm, and a disk (not --sphere)");
    }
  }
  if (!cli.normal.empty()) {
    if (!s.camera) throw InputError("--normal-in-camera: needs --rig or --preset");
    const std::vector<double> n = ParseNumbers("--normal-in-camera", cli.normal, 3, "NX,NY,NZ");
    s.normal_in_cam = Eigen::Vector3d(n[0], n[1], n[2]);
    if (!(s.normal_in_cam->norm() > 0.0)) throw InputError("--normal-in-camera: zero vector");
  }
  if (!cli.roi.empty()) {
    const std::vector<double> r = ParseNumbers("--roi", cli.roi, 4, "X,Y,W,H in pixels");
    for (double v : r) {
      if (v != std::floor(v)) throw InputError("--roi: X,Y,W,H must be whole pixels");
    }
    if (r[2] <= 0 || r[3] <= 0) throw InputError("--roi: W and H must be positive");
    s.detector.roi = cv::Rect(static_cast<int>(r[0]), static_cast<int>(r[1]),
                              static_cast<int>(r[2]), static_cast<int>(r[3]));
  }
  s.detector.polarity = cli.dark ? TargetPolarity::kDark : TargetPolarity::kBright;
  s.detector.threshold = cli.adaptive ? ThresholdMethod::kAdaptive : ThresholdMethod::kOtsu;
  return s;
}

// One image: the JSON record, and the text lines. Returns false when the file failed.
bool DetectOne(const std::string& path, const DetectOptionsCli& cli, const Setup& s,
               nlohmann::json* record, std::ostream& text) {
  (*record)["file"] = path;
  auto fail = [&](const std::string& message) {
    (*record)["ok"] = false;
    (*record)["error"] = message;
    std::cerr << "tcpcal: " << path << ": " << message << "\n";
    return false;
  };
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return fail("cannot read image (no such file)");
  cv::Mat image;
  try {
    image = ReadImage(path, ImageDepth::kEightBit);  // the detector takes CV_8UC1
  } catch (const ImageFileError& e) {
    return fail("cannot read image (" + e.problem() + ")");
  }
  const Camera* camera = s.camera ? &*s.camera : nullptr;
  if (camera != nullptr && camera->HasImageSize() &&
      (image.cols != camera->width || image.rows != camera->height)) {
    return fail("image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                " px but the " + cli.camera + " camera's calibration is for " +
                std::to_string(camera->width) + "x" + std::to_string(camera->height));
  }
  // Every blob the detector saw, with its verdict, whether or not a target is found.
  const TargetSearch search = SearchCircularTargets(image, camera, s.detector);
  nlohmann::json listed = nlohmann::json::array();
  for (const TargetCandidate& c : search.candidates) {
    const auto number = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nullptr; };
    listed.push_back({{"center_px", Json2(c.center_px)},
                      {"axes_px", {c.major_px, c.minor_px}},
                      {"contrast_dn", number(c.contrast_dn)},
                      {"saturated_fraction", number(c.saturated_fraction)},
                      {"verdict", CandidateVerdictName(c.verdict)},
                      {"reason", c.reason}});
  }
  (*record)["detector_candidates"] = listed;
  const StatusOr<CircularTarget> found = DetectCircularTarget(image, camera, s.detector);
  if (!found.ok()) return fail(found.status().message());
  const CircularTarget& t = *found;

  nlohmann::json& j = *record;
  j["ok"] = true;
  j["center_px"] = Json2(t.center_px);
  j["axes_px"] = {t.ellipse.semi_major, t.ellipse.semi_minor};
  j["angle_deg"] = t.ellipse.angle_rad * kRadToDeg;
  const Eigen::Vector2d sigma(std::sqrt(t.center_covariance_px2(0, 0)),
                              std::sqrt(t.center_covariance_px2(1, 1)));
  j["center_sigma_px"] = Json2(sigma);
  j["undistorted"] = t.undistorted;
  j["quality"] = {{"edge_rms_px", t.quality.edge_rms_px},
                  {"contrast_dn", t.quality.contrast_dn},
                  {"foreground_dn", t.quality.foreground_dn},
                  {"background_dn", t.quality.background_dn},
                  {"edge_points", t.quality.num_edge_points},
                  {"outliers", t.quality.num_outliers},
                  {"saturated_fraction", t.quality.saturated_fraction},
                  {"edge_width_px", std::isfinite(t.quality.edge_width_px)
                                        ? nlohmann::json(t.quality.edge_width_px)
                                        : nlohmann::json(nullptr)}};
  text << path << ": ellipse centre " << Px(t.center_px) << " px  (sigma " << Px(sigma, 4) << ")\n"
       << "  semi-axes " << FormatFixed(t.ellipse.semi_major, 3) << " x "
       << FormatFixed(t.ellipse.semi_minor, 3) << " px, angle "
       << FormatFixed(t.ellipse.angle_rad * kRadToDeg, 2) << " deg"
       << (t.undistorted ? " (fitted in undistorted pixels)" : "") << "\n"
       << "  quality: edge RMS " << FormatFixed(t.quality.edge_rms_px, 4) << " px, contrast "
       << FormatFixed(t.quality.contrast_dn, 1) << " DN, " << t.quality.num_edge_points
       << " edge points, " << t.quality.num_outliers << " outliers, edge 10-90 % width "
       << FormatFixed(t.quality.edge_width_px, 2) << " px\n"
       << "  " << search.candidates.size() << " candidates, " << search.targets.size()
       << " accepted by the detector\n";
  if (camera == nullptr) return true;

  const double radius_mm = 0.5 * cli.marker_diameter_mm;
  const Eigen::Matrix3d q = NormalizedConic(t.conic, *camera);
  if (cli.sphere) {
    const StatusOr<SphereCentre> sc = SphereCentreFromConic(q, radius_mm);
    if (!sc.ok()) return fail("sphere centre: " + sc.status().message());
    const Eigen::Vector2d corrected = PixelFromNormalized(*camera, sc->center_xn);
    j["corrected_center_px"] = Json2(corrected);
    j["bias_px"] = Json2(t.center_px - corrected);
    if (sc->center_in_cam) j["center_in_camera_mm"] = VectorJson(*sc->center_in_cam);
    text << "  sphere centre " << Px(corrected) << " px, bias removed "
         << Px(t.center_px - corrected) << " px (|"
         << FormatFixed((t.center_px - corrected).norm(), 3) << "| px)\n";
    if (sc->center_in_cam) {
      text << "  sphere centre in the camera frame [" << FormatFixed(sc->center_in_cam->x(), 2)
           << ", " << FormatFixed(sc->center_in_cam->y(), 2) << ", "
           << FormatFixed(sc->center_in_cam->z(), 2) << "] mm\n";
    }
    return true;
  }

  const auto poses = DiskPosesFromConic(q, radius_mm);
  if (!poses.ok()) return fail("disk pose: " + poses.status().message());
  nlohmann::json candidates = nlohmann::json::array();
  for (int k = 0; k < 2; ++k) {
    const DiskPoseCandidate& p = (*poses)[k];
    const Eigen::Vector2d corrected = PixelFromNormalized(*camera, p.center_xn);
    nlohmann::json c = {{"normal_in_camera", VectorJson(p.normal_in_cam)},
                        {"corrected_center_px", Json2(corrected)},
                        {"bias_px", Json2(t.center_px - corrected)}};
    if (p.center_in_cam) c["center_in_camera_mm"] = VectorJson(*p.center_in_cam);
    candidates.push_back(c);
    const double tilt_deg =
        std::acos(std::min(1.0, -p.normal_in_cam.dot(p.center_dir_in_cam))) * kRadToDeg;
    text << "  pose " << k + 1 << ": tilt " << FormatFixed(tilt_deg, 1) << " deg, true centre "
         << Px(corrected) << " px, bias removed " << Px(t.center_px - corrected) << " px (|"
         << FormatFixed((t.center_px - corrected).norm(), 3) << "| px)\n";
  }
  j["candidates"] = candidates;
  if (s.normal_in_cam) {
    const int k = ChooseDiskPoseByNormal(*poses, *s.normal_in_cam);
    j["chosen_candidate"] = k;
    j["corrected_center_px"] = candidates[k]["corrected_center_px"];
    j["bias_px"] = candidates[k]["bias_px"];
    const auto off_deg = [&](int i) {  // under 10 deg apart the normal hardly tells them apart
      const double c = (*poses)[i].normal_in_cam.dot(s.normal_in_cam->normalized());
      return std::acos(std::clamp(c, -1.0, 1.0)) * kRadToDeg;
    };
    text << "  the answer is pose " << k + 1 << ": its normal is " << FormatFixed(off_deg(k), 1)
         << " deg from --normal-in-camera (pose " << 2 - k << ": " << FormatFixed(off_deg(1 - k), 1)
         << (off_deg(1 - k) - off_deg(k) < 10.0 ? " deg), a weak choice: give it more exactly\n"
                                                : " deg)\n");
  } else {
    text << "  no answer: both poses fit one ellipse equally; --normal-in-camera NX,NY,NZ picks "
            "one, calibrate takes the pose both cameras agree on (docs/vision.md)\n";
  }
  if (cli.tilt_deg && (*poses)[0].center_in_cam) {
    const Eigen::Vector3d c = *(*poses)[0].center_in_cam;
    const StatusOr<Eigen::Vector2d> predicted =
        DiskBiasPx(*camera, c, TiltedNormal(c, *cli.tilt_deg * kDegToRad), radius_mm);
    if (!predicted.ok()) return fail("predicted bias: " + predicted.status().message());
    j["predicted_bias_px"] = Json2(*predicted);
    j["predicted_tilt_deg"] = *cli.tilt_deg;
    text << "  predicted bias of a " << FormatFixed(cli.marker_diameter_mm, 2) << " mm disk here ("
         << FormatFixed(c.z(), 1) << " mm deep) tilted " << FormatFixed(*cli.tilt_deg, 1)
         << " deg: " << Px(*predicted) << " px (|" << FormatFixed(predicted->norm(), 3)
         << "| px)\n";
  }
  return true;
}

int RunDetect(const DetectOptionsCli& cli) {
  const Setup setup = Prepare(cli);
  nlohmann::json records = nlohmann::json::array();
  int failed = 0;
  for (const std::string& path : cli.images) {
    nlohmann::json record;
    std::ostringstream text;
    if (!DetectOne(path, cli, setup, &record, text)) ++failed;
    records.push_back(record);
    if (!cli.json) std::cout << text.str();
  }
  if (cli.json)
    std::cout << nlohmann::json{{"images", records}, {"failed", failed}}.dump(2) << "\n";
  if (failed > 0) {
    std::cerr << "tcpcal: detect: " << failed << " of " << cli.images.size() << " images failed\n";
    return 2;
  }
  return 0;
}

void RegisterDetect(CLI::App& app, RunFn& run) {
  auto options = std::make_shared<DetectOptionsCli>();
  CLI::App* cmd = app.add_subcommand(
      "detect",
      "Sub-pixel centre of the circular target in each image; with a camera, its true centre "
      "(perspective-bias correction) and the bias removed");
  cmd->add_option("IMAGE", options->images, "8-bit (or any, read as grey) images")->required();
  auto* preset = cmd->add_option("--preset", options->preset, "built-in rig: paper-2015");
  auto* rig = cmd->add_option("--rig", options->rig_path, "OpenCV stereo YAML (M1 D1 M2 D2 R T)");
  preset->excludes(rig);
  cmd->add_option("--extrinsics", options->extrinsics_path, "extrinsics file of the two-file form")
      ->needs(rig);
  cmd->add_option("--camera", options->camera, "which camera of the rig took the images")
      ->check(CLI::IsMember({"left", "right"}));
  cmd->add_option("--marker-diameter-mm", options->marker_diameter_mm,
                  "physical diameter of the disk or sphere (mm): gives the 3-D centre and "
                  "enables --tilt-deg");
  cmd->add_option("--tilt-deg", options->tilt_deg,
                  "also predict the bias of the disk tilted by this angle from the line of sight");
  cmd->add_option("--normal-in-camera", options->normal,
                  "approximate disk normal NX,NY,NZ in the camera frame: picks one of two poses");
  cmd->add_flag("--dark", options->dark, "dark target on a light background");
  cmd->add_flag("--sphere", options->sphere, "the target is a sphere (its outline)");
  cmd->add_flag("--adaptive", options->adaptive, "adaptive instead of Otsu threshold");
  cmd->add_option("--roi", options->roi, "search only X,Y,W,H (pixels)");
  cmd->add_flag("--json", options->json, "print JSON instead of text");
  cmd->callback([options, &run] { run = [options] { return RunDetect(*options); }; });
}

}  // namespace

TCPCAL_SUBCOMMAND("detect", RegisterDetect);

}  // namespace tcpcal::cli
