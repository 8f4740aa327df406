// `--explain`: one line for each figure a summary prints that needs one (calibrate, check,
// history), so that no term is left unexplained. One table, so that the commands gloss a term
// alike.
#pragma once

#include <cstdio>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

namespace tcpcal::cli {

// The glossary block of `terms` (keys of the table below), in the order given.
inline std::string Glossary(std::initializer_list<const char*> terms) {
  static const std::vector<std::pair<std::string, std::string>> kGlossary = {
      {"tcp_mm", "the tool centre point in the flange (tool0) frame, mm: the tool data's x, y, z"},
      {"tcp_sigma_mm",
       "its 1-sigma uncertainty per flange axis, mm (the noise model's, inflated by the misfit "
       "factor when the residuals exceed it)"},
      {"tcp_95_radius_mm",
       "the radius of the ball around the TCP that holds the true TCP with 95 % probability"},
      {"sensor_from_base",
       "where the robot base is in the left camera's frame (q_wxyz: rotation as a quaternion w, "
       "x, y, z; t_mm: translation); stored in cell.json for checks, not part of the tool data"},
      {"rms_px",
       "root mean square of the target centres' residuals (measured minus predicted) over the "
       "poses used; a few tenths of a pixel is the robot's repeatability seen by the cameras"},
      {"misfit",
       "sqrt(chi2/dof): the residuals against the noise model, 1 when they fit it; above 25 the "
       "result is wrong (docs/solvers.md, \"The misfit scale\")"},
      {"chi2/dof",
       "the residuals' whitened squares summed, per degree of freedom: 1 when the data fit the "
       "noise model; a re-calibration is refused above 10 (the sensor or base moved)"},
      {"p",
       "the probability that noise alone gives a deviation this large (chi-square test with "
       "that many dof; 0: below what a double holds); FAIL needs p below the significance"},
      {"digest",
       "16 hex digits identifying the input files (FNV-1a 64 of their bytes): equal digests, "
       "the same data"},
  };
  std::string text = "\nwhat the figures mean:\n";
  for (const char* term : terms) {
    for (const auto& [key, gloss] : kGlossary) {
      if (key != term) continue;
      char label[32];
      std::snprintf(label, sizeof(label), "  %-18s ", key.c_str());
      text += label + gloss + "\n";
    }
  }
  return text;
}

}  // namespace tcpcal::cli
