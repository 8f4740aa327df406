// tcpcal triangulate: one point from a left and a right pixel, in the sensor (left camera)
// frame, with its 1-sigma uncertainty and each camera's reprojection residual.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_format.h"
#include "rig_flags.h"
#include "subcommand.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/camera/triangulation.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/units.h"

namespace tcpcal::cli {
namespace {

struct TriangulateOptionsCli {
  std::string preset;
  std::string rig_path;
  std::string extrinsics_path;
  std::string left;   // "U,V"
  std::string right;  // "U,V"
  double sigma_px = TriangulationOptions{}.sigma_px;
  std::string method = "optimal";
  bool json = false;
};

// "U,V" in pixels. Throws InputError naming the flag.
Eigen::Vector2d ParsePixel(const std::string& flag, const std::string& text) {
  const size_t comma = text.find(',');
  auto fail = [&] {
    throw InputError(flag + ": expected U,V in pixels (e.g. 640.5,512), got '" + text + "'");
  };
  if (comma == std::string::npos) fail();
  Eigen::Vector2d uv;
  const std::string parts[2] = {text.substr(0, comma), text.substr(comma + 1)};
  for (int i = 0; i < 2; ++i) {
    size_t used = 0;
    try {
      uv[i] = std::stod(parts[i], &used);
    } catch (const std::exception&) {
      fail();
    }
    // Trailing garbage ("1.5x") and non-finite values are not pixels.
    if (parts[i].find_first_not_of(" \t", used) != std::string::npos || !std::isfinite(uv[i])) {
      fail();
    }
  }
  return uv;
}

int RunTriangulate(const TriangulateOptionsCli& cli) {
  const StereoRig rig = SelectStereoRig(cli.preset, cli.rig_path, cli.extrinsics_path);
  const Eigen::Vector2d uv_left = ParsePixel("--left", cli.left);
  const Eigen::Vector2d uv_right = ParsePixel("--right", cli.right);
  if (!(std::isfinite(cli.sigma_px) && cli.sigma_px > 0.0)) {
    throw InputError("--sigma-px: must be a positive number of pixels, got " +
                     std::to_string(cli.sigma_px));
  }
  TriangulationOptions options;
  options.sigma_px = cli.sigma_px;
  const StatusOr<Triangulation> t = cli.method == "linear"
                                        ? TriangulateLinear(rig, uv_left, uv_right, options)
                                        : TriangulateOptimal(rig, uv_left, uv_right, options);
  if (!t.ok()) {
    // A data outcome (parallel rays, a point behind a camera), not malformed input: exit 1.
    std::cerr << "tcpcal: triangulation failed: " << t.status().ToString() << "\n";
    return 1;
  }
  const Eigen::Vector3d p = t->p_in_sensor;
  const Eigen::Vector3d sigma = t->SigmaMm();
  if (cli.json) {
    const nlohmann::json j = {{"point_mm", {p.x(), p.y(), p.z()}},
                              {"sigma_mm", {sigma.x(), sigma.y(), sigma.z()}},
                              {"residual_px", {t->residual_px[0], t->residual_px[1]}}};
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << "point_mm (sensor frame):  [" << FormatFixed(p.x(), 6) << ", "
            << FormatFixed(p.y(), 6) << ", " << FormatFixed(p.z(), 6) << "]\n"
            << "sigma_mm (1 sigma at " << cli.sigma_px << " px):  [" << FormatFixed(sigma.x(), 4)
            << ", " << FormatFixed(sigma.y(), 4) << ", " << FormatFixed(sigma.z(), 4) << "]\n"
            << "residual_px:              left " << FormatFixed(t->residual_px[0], 6) << ", right "
            << FormatFixed(t->residual_px[1], 6) << "\n"
            << "method " << cli.method << ", " << t->iterations << " iterations, ray angle "
            << FormatFixed(t->ray_angle_rad * kRadToDeg, 2) << " deg, rig " << rig.name << "\n";
  return 0;
}

void RegisterTriangulate(CLI::App& app, RunFn& run) {
  auto options = std::make_shared<TriangulateOptionsCli>();
  CLI::App* cmd = app.add_subcommand(
      "triangulate",
      "Triangulate one point from a left and a right pixel (sensor frame = left camera, mm)");
  auto* preset = cmd->add_option("--preset", options->preset, "built-in rig: paper-2015");
  auto* file = cmd->add_option("--rig", options->rig_path,
                               "OpenCV stereo YAML (M1 D1 M2 D2 R T), or its intrinsics file");
  preset->excludes(file);
  cmd->add_option("--extrinsics", options->extrinsics_path,
                  "extrinsics file (R T) of the two-file form; --rig is then the intrinsics")
      ->needs(file);
  cmd->add_option("--left", options->left, "left pixel U,V (OpenCV: integers are pixel centres)")
      ->required();
  cmd->add_option("--right", options->right, "right pixel U,V")->required();
  cmd->add_option("--sigma-px", options->sigma_px,
                  "pixel noise (1 sigma, each coordinate) for the uncertainty, px")
      ->capture_default_str();
  cmd->add_option("--method", options->method,
                  "optimal (minimises reprojection error) or linear (DLT)")
      ->check(CLI::IsMember({"optimal", "linear"}))
      ->capture_default_str();
  cmd->add_flag("--json", options->json,
                "print JSON: point_mm [x,y,z], sigma_mm [3], residual_px [left,right]");
  cmd->callback([options, &run] { run = [options] { return RunTriangulate(*options); }; });
}

}  // namespace

TCPCAL_SUBCOMMAND("triangulate", RegisterTriangulate);

}  // namespace tcpcal::cli
