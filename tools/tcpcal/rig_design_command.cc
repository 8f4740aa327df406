// tcpcal rig design: the lens, target size, depth of field, baseline and triangulation sigma of a
// stereo rig for a working distance and field of view (rig/rig_design.h), before the parts are
// bought. Exit 0; 1 when the target's image size is outside the useful range `plan` holds a
// design to; 2 bad input.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_format.h"
#include "rig_design_command.h"
#include "tcpcal/rig/rig_design.h"

namespace tcpcal::cli {
namespace {

struct RigDesignCli {
  RigDesignOptions design;
  std::string pixels = "1280x1024";
  bool json = false;
};

// "WxH" -> width, height; InputError naming --pixels otherwise.
void ParsePixels(const std::string& text, RigDesignOptions& o) {
  const size_t x = text.find('x');
  size_t end_w = 0, end_h = 0;
  try {
    if (x != std::string::npos) {
      o.width_px = std::stoi(text.substr(0, x), &end_w);
      o.height_px = std::stoi(text.substr(x + 1), &end_h);
    }
  } catch (const std::exception&) {
    end_w = 0;
  }
  if (x == std::string::npos || end_w != x || end_h != text.size() - x - 1 || o.width_px <= 0 ||
      o.height_px <= 0) {
    throw InputError("--pixels: expected WIDTHxHEIGHT, e.g. 1280x1024, got '" + text + "'");
  }
}

// "LABEL:" padded to the width of the other labels.
std::string Label(const std::string& label) {
  std::string text = label + ":";
  text.resize(std::max<size_t>(text.size() + 1, 22), ' ');
  return text;
}

std::string Mm(double v, int decimals = 1) { return FormatFixed(v, decimals) + " mm"; }

std::string Range(const DepthOfField& dof) {
  return FormatFixed(dof.near_mm, 1) + "-" +
         (std::isinf(dof.far_mm) ? std::string("infinity") : FormatFixed(dof.far_mm, 1)) + " mm (" +
         FormatFixed(dof.blur_px, 0) + " px blur)";
}

nlohmann::json DofJson(const DepthOfField& dof) {
  return {
      {"blur_px", dof.blur_px},
      {"near_mm", dof.near_mm},
      {"far_mm", std::isinf(dof.far_mm) ? nlohmann::json(nullptr) : nlohmann::json(dof.far_mm)}};
}

void PrintJson(const RigDesignOptions& o, const RigDesign& r) {
  const nlohmann::json j = {
      {"distance_mm", o.distance_mm},
      {"fov_mm", {o.fov_mm, r.fov_height_mm}},
      {"focal_px", r.focal_px},
      {"image_distance_mm", r.image_distance_mm},
      {"lens_focal_mm", r.lens_focal_mm},
      {"target_diameter_mm", o.target_diameter_mm},
      {"target_diameter_px", r.target_diameter_px},
      {"useful_target_px", {r.min_target_px, r.max_target_px}},
      {"useful_target_mm", {r.min_target_mm, r.max_target_mm}},
      {"target_useful", r.target_useful},
      {"baseline_mm", r.baseline_mm},
      {"convergence_deg", r.convergence_deg},
      {"f_number", o.f_number},
      {"depth_of_field", {DofJson(r.depth_of_field[0]), DofJson(r.depth_of_field[1])}},
      {"needed_half_depth_mm", r.needed_half_depth_mm},
      {"f_number_needed",
       std::isinf(r.f_number_needed) ? nlohmann::json(nullptr) : nlohmann::json(r.f_number_needed)},
      {"diffraction_px", r.diffraction_px},
      {"sigma_mm",
       {{"across", r.sigma_across_mm},
        {"vertical", r.sigma_vertical_mm},
        {"along", r.sigma_along_mm}}}};
  std::cout << j.dump(2) << "\n";
}

void PrintText(const RigDesignOptions& o, const RigDesign& r) {
  const std::string f = "f/" + FormatSignificant(o.f_number, 2);
  std::cout << "rig design: " << Mm(o.fov_mm, 0) << " field of view at " << Mm(o.distance_mm, 0)
            << ", " << o.width_px << " x " << o.height_px << " px of "
            << FormatSignificant(o.pixel_um, 3) << " um\n"
            << "focal length:         " << FormatFixed(r.focal_px, 1) << " px, "
            << Mm(r.image_distance_mm, 2) << " image distance (a " << Mm(r.lens_focal_mm, 2)
            << " lens focused at " << Mm(o.distance_mm, 0) << ")\n"
            << "field of view:        " << FormatFixed(o.fov_mm, 1) << " x " << Mm(r.fov_height_mm)
            << "\n"
            << "target:               the " << FormatSignificant(o.target_diameter_mm, 3)
            << " mm disk is " << FormatFixed(r.target_diameter_px, 1)
            << " px across: " << (r.target_useful ? "useful" : "NOT useful") << " ("
            << FormatFixed(r.min_target_px, 0) << "-" << FormatFixed(r.max_target_px, 0)
            << " px, a " << Mm(r.min_target_mm, 2) << " to " << Mm(r.max_target_mm, 1)
            << " disk here)\n"
            << "baseline:             " << Mm(r.baseline_mm)
            << (o.baseline_mm > 0.0
                    ? ""
                    : " (suggested: " + FormatSignificant(kSuggestedBaselinePerDistance, 2) +
                          " x the distance)")
            << ", optical axes converging at " << FormatFixed(r.convergence_deg, 1) << " deg\n"
            << Label("depth of field " + f) << Range(r.depth_of_field[0]) << ", "
            << Range(r.depth_of_field[1]) << "\n"
            << "the poses need:       " << FormatFixed(o.distance_mm, 0) << " +- "
            << Mm(r.needed_half_depth_mm) << " (the rim at " << FormatSignificant(o.tilt_deg, 3)
            << " deg and " << Mm(o.travel_mm, 0) << " of travel): "
            << (std::isinf(r.f_number_needed)
                    ? std::string("no f-number up to f/64 holds it at 2 px")
                : r.f_number_needed <= 0.5
                    ? std::string("any f-number holds it at 2 px")
                    : "f/" + FormatFixed(r.f_number_needed, 1) + " holds it at 2 px")
            << "\n"
            << Label("diffraction at " + f) << FormatFixed(r.diffraction_px, 1)
            << " px (Airy disk, " << FormatSignificant(o.wavelength_nm, 3) << " nm)\n"
            << "triangulation sigma:  " << Mm(r.sigma_across_mm, 4) << " across, "
            << Mm(r.sigma_vertical_mm, 4) << " vertical, " << Mm(r.sigma_along_mm, 4)
            << " along the depth (centres to " << FormatSignificant(o.sigma_px, 3)
            << " px per coordinate)\n";
  if (!r.target_useful) {
    std::cout << "the target is outside the useful range: a disk of " << Mm(r.min_target_mm, 2)
              << " to " << Mm(r.max_target_mm, 1) << ", or another lens (--fov-mm) or distance\n";
  }
}

int RunRigDesign(RigDesignCli cli) {
  RigDesignOptions& o = cli.design;
  ParsePixels(cli.pixels, o);
  CheckPositive("--distance-mm", o.distance_mm, false);
  CheckPositive("--fov-mm", o.fov_mm, false);
  CheckPositive("--pixel-um", o.pixel_um, false);
  CheckPositive("--marker-diameter-mm", o.target_diameter_mm, false);
  CheckPositive("--sigma-px", o.sigma_px, false);
  CheckPositive("--baseline-mm", o.baseline_mm, true);
  CheckPositive("--f-number", o.f_number, false);
  CheckPositive("--travel-mm", o.travel_mm, true);
  Require(o.tilt_deg >= 0.0 && o.tilt_deg < 90.0, "--tilt-deg", "must be in [0, 90)", o.tilt_deg);
  const RigDesign r = DesignRig(o);
  if (cli.json) {
    PrintJson(o, r);
  } else {
    PrintText(o, r);
  }
  return r.target_useful ? 0 : 1;
}

}  // namespace

void AddRigDesign(CLI::App& rig, RunFn& run) {
  auto o = std::make_shared<RigDesignCli>();
  CLI::App* cmd = rig.add_subcommand(
      "design",
      "Lens, target size, depth of field, baseline and triangulation sigma for a working "
      "distance and field of view (exit 1 when the target's image size is not useful)");
  cmd->add_option("--distance-mm", o->design.distance_mm, "working distance, target to cameras")
      ->required();
  cmd->add_option("--fov-mm", o->design.fov_mm,
                  "field of view's width at that distance (along the sensor's width), mm")
      ->required();
  cmd->add_option("--pixel-um", o->design.pixel_um, "pixel pitch, um")->capture_default_str();
  cmd->add_option("--pixels", o->pixels, "sensor size, WIDTHxHEIGHT px")->capture_default_str();
  cmd->add_option("--marker-diameter-mm", o->design.target_diameter_mm, "target disk diameter")
      ->capture_default_str();
  cmd->add_option("--sigma-px", o->design.sigma_px, "target centre sigma per image coordinate")
      ->capture_default_str();
  cmd->add_option("--baseline-mm", o->design.baseline_mm, "baseline (0: 0.6 x the distance)")
      ->capture_default_str();
  cmd->add_option("--f-number", o->design.f_number, "aperture for the depth of field")
      ->capture_default_str();
  cmd->add_option("--tilt-deg", o->design.tilt_deg, "tilt of the calibration's orientations")
      ->capture_default_str();
  cmd->add_option("--travel-mm", o->design.travel_mm,
                  "the translations' travel along a line of sight, mm")
      ->capture_default_str();
  cmd->add_flag("--json", o->json, "print JSON instead of text");
  cmd->callback([o, &run] { run = [o] { return RunRigDesign(*o); }; });
}

}  // namespace tcpcal::cli
