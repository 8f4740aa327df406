#include "tcpcal/pipeline/image_dataset.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <opencv2/core/eigen.hpp>

#include "tcpcal/calib/maximum_likelihood.h"
#include "tcpcal/dataset/dataset_writer.h"
#include "tcpcal/sim/simulation.h"
#include "tcpcal/sim/testing/simulate_or_die.h"
#include "tcpcal/util/atomic_file.h"
#include "tcpcal/util/input_error.h"
#include "tcpcal/util/testing/fresh_dir.h"
#include "tcpcal/util/units.h"
#include "tcpcal/vision/image_file.h"

namespace tcpcal {
namespace {

using testing::FreshTestDir;
using testing::SimulateOrDie;

namespace fs = std::filesystem;

double MaxPixelError(const ImageDataset& ds, const SimulatedDataset& sim, bool raw) {
  double worst = 0.0;
  for (size_t i = 0; i < ds.poses.size(); ++i) {
    const DatasetPose& p = ds.poses[i];
    if (!p.used()) continue;
    const Eigen::Vector2d l = raw ? p.left.raw_center_px : p.left.center_px;
    const Eigen::Vector2d r = raw ? p.right.raw_center_px : p.right.center_px;
    worst = std::max(
        {worst, (l - sim.poses[i].gt_uv_left).norm(), (r - sim.poses[i].gt_uv_right).norm()});
  }
  return worst;
}

// The whole chain on one simulated dataset: render -> write -> read -> detect ->
// correct -> solve, compared with the truth the simulator wrote.
void RunEndToEnd(TargetType type, double diameter_mm, const std::string& name) {
  SimulationOptions options;
  options.seed = 3;
  options.cell.markers[0].type = type;
  options.cell.markers[0].diameter_mm = diameter_mm;
  const SimulatedDataset sim = SimulateOrDie(options);
  const fs::path dir = FreshTestDir("imgds_" + name);
  WriteDataset(sim, dir);

  const ImageDataset ds = LoadImageDataset(dir);
  ASSERT_EQ(ds.poses.size(), sim.poses.size());
  for (const DatasetPose& p : ds.poses) EXPECT_TRUE(p.used()) << p.pose.id << ": " << p.skip_reason;
  EXPECT_EQ(ds.marker.type, type);

  // Corrected centres sit on the true projections to a few hundredths of a pixel; the raw
  // ellipse centres of the tilted poses do not (that is the bias being corrected).
  const double corrected = MaxPixelError(ds, sim, /*raw=*/false);
  EXPECT_LT(corrected, 0.08);
  if (type == TargetType::kDisk) {
    EXPECT_GT(MaxPixelError(ds, sim, /*raw=*/true), 2.0 * corrected);
  }

  NoiseModel noise;
  noise.robot_sigma_mm = options.repeatability.position_sigma_mm;
  noise.robot_sigma_deg = options.repeatability.rotation_sigma_rad * kRadToDeg;
  auto estimate = EstimateTcpMaximumLikelihood(ds.rig, ds.Samples(), noise);
  ASSERT_TRUE(estimate.ok()) << estimate.status().ToString();
  const Eigen::Vector3d error = estimate->tcp_in_flange - sim.cell.gt_flange_from_tool.translation;
  // Within 3 sigma per axis (a 0.27 % chance per axis for a correct sigma; fixed seed).
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(std::abs(error[k]), 3.0 * estimate->tcp_sigma_mm[k] + 1e-4)
        << "axis " << k << " error " << error.transpose() << " sigma "
        << estimate->tcp_sigma_mm.transpose();
  }
  EXPECT_LT(estimate->tcp_sigma_mm.maxCoeff(), 0.06);
  fs::remove_all(dir);
}

TEST(ImageDatasetTest, EndToEndDiskWithinThreeSigmaOfTruth) {
  RunEndToEnd(TargetType::kDisk, 6.0, "disk");
}

TEST(ImageDatasetTest, EndToEndSphereWithinThreeSigmaOfTruth) {
  RunEndToEnd(TargetType::kSphere, 10.0, "sphere");
}

TEST(ImageDatasetTest, MissingAndBlankImagesSkipThePoseWithItsReason) {
  SimulationOptions options;
  options.seed = 5;
  const SimulatedDataset sim = SimulateOrDie(options);
  const fs::path dir = FreshTestDir("imgds_skips");
  WriteDataset(sim, dir);
  const std::string missing = sim.poses[1].id, blank = sim.poses[7].id, garbage = sim.poses[9].id;
  fs::remove(dir / "left" / (missing + ".png"));
  WritePng(dir / "right" / (blank + ".png"),
           cv::Mat(sim.poses[7].right_image.size(), CV_8UC1, cv::Scalar(12)));
  WriteFileAtomically(dir / "left" / (garbage + ".png"), "not a png");

  const ImageDataset ds = LoadImageDataset(dir);
  ASSERT_EQ(ds.poses.size(), sim.poses.size());
  EXPECT_NE(ds.poses[1].skip_reason.find("missing"), std::string::npos) << ds.poses[1].skip_reason;
  EXPECT_NE(ds.poses[7].skip_reason.find("right/" + blank + ".png"), std::string::npos)
      << ds.poses[7].skip_reason;
  EXPECT_NE(ds.poses[9].skip_reason.find("unreadable"), std::string::npos)
      << ds.poses[9].skip_reason;
  EXPECT_EQ(ds.Samples().size(), sim.poses.size() - 3);
  EXPECT_EQ(ds.SkippedPoses().size(), 3u);
  fs::remove_all(dir);
}

TEST(ImageDatasetTest, OpenCvOnlyRigTakesImageSizeFromImages) {
  SimulationOptions options;
  options.seed = 6;
  options.trajectory.num_translations = 4;
  options.trajectory.num_orientations = 3;
  const SimulatedDataset sim = SimulateOrDie(options);
  const fs::path dir = FreshTestDir("imgds_opencv_rig");
  WriteDataset(sim, dir);
  // Rewrite rig.yaml with only the keys OpenCV's stereo_calib sample writes.
  const StereoRig& rig = sim.cell.rig;
  cv::FileStorage fs_out((dir / "rig.yaml").string(), cv::FileStorage::WRITE);
  cv::Mat m1, d1, m2, d2, r, t;
  cv::eigen2cv(rig.left.K(), m1);
  cv::eigen2cv(rig.right.K(), m2);
  cv::eigen2cv(Eigen::Matrix<double, 1, 5>(rig.left.dist.transpose()), d1);
  cv::eigen2cv(Eigen::Matrix<double, 1, 5>(rig.right.dist.transpose()), d2);
  cv::eigen2cv(rig.right_from_left.RotationMatrix(), r);
  cv::eigen2cv(Eigen::Vector3d(rig.right_from_left.translation), t);
  fs_out << "M1" << m1 << "D1" << d1 << "M2" << m2 << "D2" << d2 << "R" << r << "T" << t;
  fs_out.release();

  const ImageDataset ds = LoadImageDataset(dir);
  EXPECT_EQ(ds.rig.left.width, 1280);
  EXPECT_EQ(ds.rig.left.height, 1024);
  bool noted = false;
  for (const std::string& n : ds.notes) noted |= n.find("image size taken") != std::string::npos;
  EXPECT_TRUE(noted);
  EXPECT_EQ(ds.Samples().size(), sim.poses.size());
  fs::remove_all(dir);
}

TEST(ImageDatasetTest, BadFolderAndRigAreInputErrors) {
  EXPECT_THROW(LoadImageDataset("/nonexistent/tcpcal/dataset"), InputError);
  const fs::path dir = FreshTestDir("imgds_bad");
  fs::create_directories(dir);
  try {
    LoadImageDataset(dir);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("rig.yaml"), std::string::npos) << e.what();
  }
  WriteFileAtomically(dir / "dataset.json", "{not json");
  EXPECT_THROW(LoadImageDataset(dir), InputError);
  fs::remove_all(dir);
}

// Images held in memory measure exactly as the same images in a folder: the same centres, the
// same covariances, the same skips (a blank image), named by the pose id instead of the file.
TEST(ImageDatasetTest, ImagesInMemoryMeasureAsTheFolderDoes) {
  SimulationOptions options;
  options.seed = 5;
  options.trajectory.num_translations = 3;
  options.trajectory.num_orientations = 3;
  SimulatedDataset sim = SimulateOrDie(options);
  const cv::Mat blank = cv::Mat::zeros(sim.poses[1].left_image.size(), CV_8UC1);
  sim.poses[1].left_image = blank.clone();
  const fs::path dir = FreshTestDir("imgds_memory");
  WriteDataset(sim, dir);
  const ImageDataset from_folder = LoadImageDataset(dir);

  std::vector<RobotPose> poses;
  std::vector<StereoImages> images;
  for (const DatasetPose& p : from_folder.poses) poses.push_back(p.pose);
  for (const SimulatedPose& p : sim.poses) images.push_back({p.left_image, p.right_image});
  const ImageDataset in_memory =
      MeasureImageDataset(from_folder.rig, from_folder.targets, poses, images);
  ASSERT_EQ(in_memory.poses.size(), from_folder.poses.size());
  for (size_t i = 0; i < in_memory.poses.size(); ++i) {
    const DatasetPose& a = in_memory.poses[i];
    const DatasetPose& b = from_folder.poses[i];
    EXPECT_EQ(a.used(), b.used()) << a.pose.id;
    if (!b.used()) {
      EXPECT_NE(a.skip_reason.find("left/" + a.pose.id + ":"), std::string::npos) << a.skip_reason;
      EXPECT_EQ(a.skip_reason.find(".png"), std::string::npos) << a.skip_reason;
      continue;
    }
    EXPECT_EQ(a.left.center_px, b.left.center_px) << a.pose.id;
    EXPECT_EQ(a.right.center_px, b.right.center_px) << a.pose.id;
    EXPECT_EQ(a.left.covariance_px2, b.left.covariance_px2) << a.pose.id;
  }
  EXPECT_FALSE(in_memory.poses[1].used());
  images.pop_back();
  EXPECT_THROW(MeasureImageDataset(from_folder.rig, from_folder.targets, poses, images),
               InputError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace tcpcal
