// Simulated cells the pipeline tests share (sim/synthetic_scene.h): a cell file from a full
// 12-pose calibration, and check or re-calibration poses of the same cell.
#pragma once

#include "tcpcal/calib/tcp_calibration.h"
#include "tcpcal/dataset/cell_file.h"
#include "tcpcal/sim/synthetic_scene.h"
#include "tcpcal/util/check.h"

namespace tcpcal::testing {

inline const StereoRig& PaperRig() {
  static const StereoRig rig = StereoRigPreset("paper-2015").value();
  return rig;
}

inline NoiseModel PixelNoise() {
  NoiseModel noise;
  noise.sigma_px = 0.1;
  return noise;
}

// `tilts` orientation poses (and `translations` pure translations) of the default cell.
inline SyntheticScene Scene(
    int translations, int tilts, uint64_t seed,
    const Eigen::Vector3d& gt_tcp_in_flange = SyntheticSceneOptions{}.gt_tcp_in_flange) {
  PaperDesignOptions design;
  design.num_translations = translations;
  design.num_tilts = tilts;
  SyntheticSceneOptions o;
  o.noise = PixelNoise();
  o.seed = seed;
  o.gt_tcp_in_flange = gt_tcp_in_flange;
  return SimulateTcpScene(PaperDesign(design), o, &PaperRig());
}

// The cell file of a full calibration on 6 translations and 6 tilts.
inline CellFile CalibratedCell() {
  const SyntheticScene scene = Scene(6, 6, 7);
  TcpCalibrationOptions options;
  options.noise = PixelNoise();
  const StatusOr<TcpEstimate> e = CalibrateTcp(PaperRig(), scene.pixels, options);
  TCPCAL_CHECK(e.ok());
  return MakeCellFile(*e, PaperRig(), "gripper", "sim", "2026-01-01T00:00:00Z");
}

}  // namespace tcpcal::testing
