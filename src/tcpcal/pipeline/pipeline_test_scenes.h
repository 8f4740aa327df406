// Simulated cells the pipeline tests and benchmarks share (sim/synthetic_scene.h): a cell file
// from a full 12-pose calibration, check or re-calibration poses of the same cell, and a
// rendered simulation measured from memory.
#pragma once

#include "tcpcal/calib/tcp_calibration.h"
#include "tcpcal/camera/testing/paper_rig.h"
#include "tcpcal/dataset/cell_file.h"
#include "tcpcal/pipeline/image_dataset.h"
#include "tcpcal/sim/simulation.h"
#include "tcpcal/sim/synthetic_scene.h"
#include "tcpcal/util/check.h"

namespace tcpcal::testing {

inline NoiseModel PixelNoise() {
  NoiseModel noise;
  noise.sigma_px = 0.1;
  return noise;
}

// The first `translations` (0..6) translations and first `tilts` (0..6) tilts of the paper's
// 12-pose design, measured in one cell: the simulation's sensor_from_base is the same for every
// seed and TCP (the sensor is placed for the default TCP, then kept), so that a cell file made
// from one scene holds for the others.
inline SyntheticScene Scene(
    int translations, int tilts, uint64_t seed,
    const Eigen::Vector3d& gt_tcp_in_flange = SyntheticSceneOptions{}.gt_tcp_in_flange) {
  const TcpDesign design = PaperDesign();
  const Rigid3 sensor_from_base = SyntheticSensorFromBase(design, SyntheticSceneOptions{});
  SyntheticSceneOptions o;
  o.noise = PixelNoise();
  o.seed = seed;
  o.gt_tcp_in_flange = gt_tcp_in_flange;
  o.tcp_in_sensor_at_first_pose =
      sensor_from_base * (design.base_from_flange.front() * gt_tcp_in_flange);
  SyntheticScene all = SimulateTcpScene(design, o, &PaperRig());
  SyntheticScene s = all;
  s.pixels.clear();
  s.points.clear();
  for (size_t i = 0; i < all.pixels.size(); ++i) {
    const bool keep =
        static_cast<int>(i) < translations || (i >= 6 && static_cast<int>(i) < 6 + tilts);
    if (!keep) continue;
    s.pixels.push_back(all.pixels[i]);
    s.points.push_back(all.points[i]);
  }
  return s;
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

// A rendered simulation (options.render_images) measured as `tcpcal calibrate` measures its
// folder: the reported flange poses as pose rows and each pose's two images, in order.
inline ImageDataset MeasureSimulatedImages(const SimulatedDataset& ds,
                                           const ImageDatasetOptions& options = {}) {
  std::vector<RobotPose> poses;
  std::vector<StereoImages> images;
  for (const SimulatedPose& p : ds.poses) {
    RobotPose row;
    row.id = p.id;
    row.base_from_flange = p.base_from_flange;
    row.kind = p.kind;
    poses.push_back(row);
    images.push_back({p.left_image, p.right_image});
  }
  return MeasureImageDataset(ds.cell.rig, ds.cell.markers, poses, std::move(images), options);
}

}  // namespace tcpcal::testing
