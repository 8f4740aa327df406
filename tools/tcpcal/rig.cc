// tcpcal rig show | save | design: what a stereo rig is and sees (intrinsics, baseline, the angle
// between the optical axes, where they pass closest, the field of view there), writing a rig file,
// and designing one (rig_design_command.cc).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_format.h"
#include "rig_design_command.h"
#include "rig_flags.h"
#include "subcommand.h"
#include "tcpcal/camera/stereo_geometry.h"
#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/util/units.h"

namespace tcpcal::cli {
namespace {

struct RigSelection {
  std::string preset;
  std::string rig_path;
  std::string extrinsics_path;
};

struct RigShowOptions {
  RigSelection rig;
  bool json = false;
};

struct RigSaveOptions {
  RigSelection rig;
  std::string out_path;
};

void AddRigSelection(CLI::App& app, RigSelection& rig) {
  auto* preset = app.add_option("--preset", rig.preset, "built-in rig: paper-2015");
  auto* file = app.add_option(
      "--rig", rig.rig_path,
      "OpenCV stereo YAML (M1 D1 M2 D2 R T [image_width image_height]), or its intrinsics file");
  preset->excludes(file);
  app.add_option("--extrinsics", rig.extrinsics_path,
                 "extrinsics file (R T) of the two-file form; --rig is then the intrinsics")
      ->needs(file);
}

StereoRig Select(const RigSelection& s) {
  return SelectStereoRig(s.preset, s.rig_path, s.extrinsics_path);
}

double Degrees(double rad) { return rad * kRadToDeg; }

std::string Vector(const Eigen::Vector3d& v, int decimals) {
  return "[" + FormatFixed(v.x(), decimals) + ", " + FormatFixed(v.y(), decimals) + ", " +
         FormatFixed(v.z(), decimals) + "]";
}

nlohmann::json CameraJson(const Camera& c) {
  return {{"width_px", c.width}, {"height_px", c.height}, {"fx_px", c.fx},   {"fy_px", c.fy},
          {"cx_px", c.cx},       {"cy_px", c.cy},         {"k1", c.dist[0]}, {"k2", c.dist[1]},
          {"p1", c.dist[2]},     {"p2", c.dist[3]},       {"k3", c.dist[4]}};
}

nlohmann::json VectorJson(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json FieldOfViewJson(const std::optional<FieldOfView>& fov) {
  if (!fov.has_value()) return nullptr;
  return {{"depth_mm", fov->depth_mm}, {"width_mm", fov->width_mm}, {"height_mm", fov->height_mm}};
}

void PrintCamera(const char* label, const Camera& c) {
  std::cout << label
            << (c.HasImageSize()
                    ? std::to_string(c.width) + " x " + std::to_string(c.height) + " px"
                    : std::string("image size unknown"))
            << "\n"
            << "    fx " << FormatFixed(c.fx, 6) << "  fy " << FormatFixed(c.fy, 6) << "  cx "
            << FormatFixed(c.cx, 6) << "  cy " << FormatFixed(c.cy, 6) << "  (px)\n"
            << "    k1 " << FormatFixed(c.dist[0], 6) << "  k2 " << FormatFixed(c.dist[1], 6)
            << "  p1 " << FormatFixed(c.dist[2], 6) << "  p2 " << FormatFixed(c.dist[3], 6)
            << "  k3 " << FormatFixed(c.dist[4], 6) << "\n";
}

int RunRigShow(const RigShowOptions& options) {
  const StereoRig rig = Select(options.rig);
  const StereoGeometry g = DescribeStereoRig(rig);
  const Eigen::Matrix3d r = rig.right_from_left.RotationMatrix();
  if (options.json) {
    nlohmann::json j;
    j["name"] = rig.name;
    j["left"] = CameraJson(rig.left);
    j["right"] = CameraJson(rig.right);
    j["right_from_left"] = {
        {"R", {VectorJson(r.row(0)), VectorJson(r.row(1)), VectorJson(r.row(2))}},
        {"T_mm", VectorJson(rig.right_from_left.translation)}};
    j["baseline_mm"] = g.baseline_mm;
    j["optical_axes_angle_deg"] = Degrees(g.optical_axes_angle_rad);
    if (g.closest_approach.has_value()) {
      j["closest_approach"] = {
          {"distance_along_left_mm", g.closest_approach->distance_along_left_mm},
          {"distance_along_right_mm", g.closest_approach->distance_along_right_mm},
          {"gap_mm", g.closest_approach->gap_mm},
          {"midpoint_in_sensor_mm", VectorJson(g.closest_approach->midpoint_in_sensor)}};
    } else {
      j["closest_approach"] = nullptr;
    }
    j["field_of_view"] = {{"left", FieldOfViewJson(g.left_field_of_view)},
                          {"right", FieldOfViewJson(g.right_field_of_view)}};
    j["notes"] = rig.notes;
    std::cout << j.dump(2) << "\n";
    return 0;
  }

  std::cout << "rig: " << rig.name << "\n";
  PrintCamera("left camera (sensor frame):  ", rig.left);
  PrintCamera("right camera:                ", rig.right);
  std::cout << "right_from_left (x_right = R x_left + T):\n";
  for (int i = 0; i < 3; ++i) {
    std::cout << "    R " << Vector(r.row(i), 6)
              << (i == 0 ? "   T " + Vector(rig.right_from_left.translation, 6) + " mm" : "")
              << "\n";
  }
  std::cout << "baseline:                    " << FormatFixed(g.baseline_mm, 3) << " mm\n"
            << "angle between optical axes:  " << FormatFixed(Degrees(g.optical_axes_angle_rad), 3)
            << " deg\n";
  if (g.closest_approach.has_value()) {
    const OpticalAxesClosestApproach& a = *g.closest_approach;
    std::cout << "optical axes pass closest:   " << FormatFixed(a.distance_along_left_mm, 1)
              << " mm in front of the left camera (" << FormatFixed(a.distance_along_right_mm, 1)
              << " mm along the right axis), gap " << FormatFixed(a.gap_mm, 2) << " mm, midpoint "
              << Vector(a.midpoint_in_sensor, 1) << " mm in the sensor frame\n";
  } else {
    std::cout << "optical axes pass closest:   nowhere in front (parallel or diverging axes)\n";
  }
  auto print_fov = [](const char* label, const std::optional<FieldOfView>& fov) {
    std::cout << label;
    if (fov.has_value()) {
      std::cout << FormatFixed(fov->width_mm, 1) << " x " << FormatFixed(fov->height_mm, 1)
                << " mm at " << FormatFixed(fov->depth_mm, 1) << " mm depth\n";
    } else {
      std::cout << "unknown (no closest approach or no image size)\n";
    }
  };
  print_fov("field of view there, left:   ", g.left_field_of_view);
  print_fov("field of view there, right:  ", g.right_field_of_view);
  if (!rig.notes.empty()) {
    std::cout << "notes:\n";
    for (const std::string& note : rig.notes) std::cout << "  - " << note << "\n";
  }
  return 0;
}

void RegisterRig(CLI::App& app, RunFn& run) {
  CLI::App* rig =
      app.add_subcommand("rig", "Stereo rig: design one, show what it is and sees, save it");
  rig->require_subcommand(1);

  auto show_options = std::make_shared<RigShowOptions>();
  CLI::App* show = rig->add_subcommand(
      "show",
      "Intrinsics of both cameras, baseline, angle between the optical axes, where the axes "
      "pass closest and the field of view there");
  AddRigSelection(*show, show_options->rig);
  show->add_flag("--json", show_options->json, "print JSON instead of text");
  show->callback(
      [show_options, &run] { run = [show_options] { return RunRigShow(*show_options); }; });

  auto save_options = std::make_shared<RigSaveOptions>();
  CLI::App* save = rig->add_subcommand(
      "save", "Write a rig (e.g. a preset) as an OpenCV stereo YAML file that --rig reads");
  AddRigSelection(*save, save_options->rig);
  save->add_option("--out", save_options->out_path, "output file (.yml; .xml and .json also)")
      ->required();
  save->callback([save_options, &run] {
    run = [save_options] {
      SaveStereoRig(Select(save_options->rig), save_options->out_path);
      return 0;
    };
  });

  AddRigDesign(*rig, run);
}

}  // namespace

TCPCAL_SUBCOMMAND("rig", RegisterRig);

}  // namespace tcpcal::cli
