#include "tcpcal/rig/rig_design.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "tcpcal/camera/stereo_rig.h"
#include "tcpcal/camera/triangulation.h"
#include "tcpcal/geometry/rigid3.h"
#include "tcpcal/geometry/so3.h"

namespace tcpcal {
namespace {

// The paper's cell: 165 mm, a 90 mm field of view on 1280 pixels of 5.3 um.
RigDesignOptions PaperCell() {
  RigDesignOptions o;
  o.distance_mm = 165.0;
  o.fov_mm = 90.0;
  return o;
}

// Each figure against the arithmetic written out (rig_design.h gives the formulas).
TEST(RigDesignTest, ThePaperCellByHand) {
  const RigDesign r = DesignRig(PaperCell());
  EXPECT_NEAR(r.focal_px, 1280.0 * 165.0 / 90.0, 1e-9);                         // 2346.667 px
  EXPECT_NEAR(r.image_distance_mm, 2346.6667 * 0.0053, 1e-6);                   // 12.437 mm
  EXPECT_NEAR(r.lens_focal_mm, 165.0 * 12.437333 / (165.0 + 12.437333), 1e-5);  // 11.566 mm
  EXPECT_NEAR(r.fov_height_mm, 90.0 * 1024.0 / 1280.0, 1e-9);
  EXPECT_NEAR(r.target_diameter_px, 2346.6667 * 6.0 / 165.0, 1e-4);  // 85.33 px
  EXPECT_EQ(r.min_target_px, 8.0);
  EXPECT_EQ(r.max_target_px, 512.0);
  EXPECT_NEAR(r.min_target_mm, 8.0 * 165.0 / 2346.6667, 1e-6);  // 0.5625 mm
  EXPECT_TRUE(r.target_useful);
  // Baseline 0.6 D = 99 mm: half-angle atan(0.3), each ray 172.27 mm long.
  EXPECT_NEAR(r.baseline_mm, 99.0, 1e-12);
  EXPECT_NEAR(r.convergence_deg, 2.0 * std::atan(0.3) * 180.0 / M_PI, 1e-9);  // 33.40 deg
  EXPECT_NEAR(r.ray_length_mm, std::sqrt(165.0 * 165.0 + 49.5 * 49.5), 1e-9);
  // Ray sigma 172.265 * 0.1 / 2346.667 = 0.0073408 mm; cos a = 1/sqrt(1.09), sin a = 0.3 cos a.
  const double ray_sigma = 172.26506 * 0.1 / 2346.6667;
  EXPECT_NEAR(r.sigma_vertical_mm, ray_sigma / std::sqrt(2.0), 1e-8);                  // 0.00519
  EXPECT_NEAR(r.sigma_across_mm, ray_sigma * std::sqrt(1.09) / std::sqrt(2.0), 1e-8);  // 0.00542
  EXPECT_NEAR(r.sigma_along_mm, ray_sigma * std::sqrt(1.09) / (0.3 * std::sqrt(2.0)),
              1e-7);  // 0.01806
  // Depth of field at f/8 for a one-pixel blur: H = f^2 / (8 * 0.0053) + f = 3166.3 mm,
  // sharp from 165 H / (H + 153.43) = 157.37 to 165 H / (H - 153.43) = 173.40 mm.
  const double f = 11.565546;
  const double h1 = f * f / (8.0 * 0.0053) + f;
  EXPECT_NEAR(r.depth_of_field[0].near_mm, 165.0 * h1 / (h1 + 165.0 - f), 1e-4);
  EXPECT_NEAR(r.depth_of_field[0].far_mm, 165.0 * h1 / (h1 - 165.0 + f), 1e-4);
  EXPECT_NEAR(r.depth_of_field[0].near_mm, 157.37, 0.01);
  EXPECT_NEAR(r.depth_of_field[0].far_mm, 173.40, 0.01);
  EXPECT_EQ(r.depth_of_field[1].blur_px, 2.0);
  // The tilts of 25 deg move the rim by 3 sin 25 = 1.27 mm, the translations by 15 mm.
  EXPECT_NEAR(r.needed_half_depth_mm, 3.0 * std::sin(25.0 * M_PI / 180.0) + 15.0, 1e-12);
  // Airy disk: 2.44 * 550 nm * 8 = 10.7 um = 2.03 px.
  EXPECT_NEAR(r.diffraction_px, 2.44 * 0.00055 * 8.0 / 0.0053, 1e-9);
}

// The f-number found holds the needed range at two pixels, and one a little wider does not.
TEST(RigDesignTest, TheFNumberNeededIsTheSmallestThatHoldsTheRange) {
  RigDesignOptions o = PaperCell();
  const RigDesign r = DesignRig(o);
  ASSERT_TRUE(std::isfinite(r.f_number_needed));
  EXPECT_GT(r.f_number_needed, 8.0);  // f/8 holds only +-16 mm at two pixels, short of 16.27
  o.f_number = r.f_number_needed * 1.0001;
  const RigDesign at = DesignRig(o);
  EXPECT_LE(at.depth_of_field[1].near_mm, 165.0 - r.needed_half_depth_mm);
  EXPECT_GE(at.depth_of_field[1].far_mm, 165.0 + r.needed_half_depth_mm);
  o.f_number = r.f_number_needed * 0.999;
  const RigDesign below = DesignRig(o);
  EXPECT_GT(below.depth_of_field[1].near_mm, 165.0 - r.needed_half_depth_mm);
  // Nothing to hold: the widest aperture tried.
  o.travel_mm = 0.0;
  o.tilt_deg = 0.0;
  EXPECT_EQ(DesignRig(o).f_number_needed, 0.5);
}

// Outside the useful range at both ends, with the target sizes that would be inside it.
TEST(RigDesignTest, TargetsOutsideTheUsefulRangeAreNotUseful) {
  RigDesignOptions o;
  o.distance_mm = 1354.0;
  o.fov_mm = 3200.0;  // f = 541.6 px: a 6 mm disk is 2.4 px across
  const RigDesign far = DesignRig(o);
  EXPECT_NEAR(far.target_diameter_px, 1280.0 / 3200.0 * 6.0, 1e-9);
  EXPECT_FALSE(far.target_useful);
  EXPECT_NEAR(far.min_target_mm, 8.0 * 3200.0 / 1280.0, 1e-9);  // 20 mm
  o = PaperCell();
  o.target_diameter_mm = 40.0;  // 569 px, above half of 1024
  EXPECT_FALSE(DesignRig(o).target_useful);
  o.target_diameter_mm = 36.0;  // exactly 512 px: still in range
  EXPECT_TRUE(DesignRig(o).target_useful);
}

// A baseline given is used as given; a longer one trades the across-depth sigma for depth.
TEST(RigDesignTest, AGivenBaselineIsUsed) {
  RigDesignOptions o = PaperCell();
  o.baseline_mm = 330.0;  // half-angle 45 deg
  const RigDesign r = DesignRig(o);
  EXPECT_NEAR(r.convergence_deg, 90.0, 1e-9);
  EXPECT_NEAR(r.sigma_across_mm, r.sigma_along_mm, 1e-12);
  EXPECT_NEAR(r.sigma_across_mm, r.ray_length_mm * 0.1 / r.focal_px,
              1e-12);  // s / (sqrt2 * cos 45)
}

// Far beyond the hyperfocal distance everything behind is sharp.
TEST(RigDesignTest, BeyondTheHyperfocalDistanceTheFarLimitIsInfinite) {
  RigDesignOptions o;
  o.distance_mm = 20000.0;
  o.fov_mm = 10000.0;
  o.f_number = 16.0;
  EXPECT_EQ(DesignRig(o).depth_of_field[1].far_mm, std::numeric_limits<double>::infinity());
}

// The closed-form sigmas against the camera layer's triangulation covariance for the designed
// rig built as two pinhole cameras: centres at x = -+B/2, optical axes through the target at
// (0, 0, D), the target on both principal points. The covariance is in the left camera's frame,
// turned here into the rig's (x along the baseline, z along the depth).
TEST(RigDesignTest, SigmasAreTheTriangulationCovarianceOfTheDesignedRig) {
  for (const double baseline_mm : {0.0, 60.0, 250.0}) {
    RigDesignOptions o = PaperCell();
    o.baseline_mm = baseline_mm;
    const RigDesign r = DesignRig(o);
    const double d = o.distance_mm, half = 0.5 * r.baseline_mm;
    const Eigen::Vector3d target_in_rig(0.0, 0.0, d);
    const auto camera_from_rig = [&](double x_mm) {
      const Eigen::Vector3d centre(x_mm, 0.0, 0.0);
      const Eigen::Quaterniond rotation =
          RotationBetween(target_in_rig - centre, Eigen::Vector3d::UnitZ());
      return Rigid3(rotation, -(rotation * centre));
    };
    const Rigid3 left_from_rig = camera_from_rig(-half), right_from_rig = camera_from_rig(half);
    StereoRig rig;
    for (Camera* camera : {&rig.left, &rig.right}) {
      camera->fx = camera->fy = r.focal_px;
      camera->cx = 640.0;
      camera->cy = 512.0;
      camera->width = o.width_px;
      camera->height = o.height_px;
    }
    rig.right_from_left = right_from_rig * left_from_rig.Inverse();
    const Eigen::Vector3d p_in_left = left_from_rig * target_in_rig;
    TriangulationOptions options;
    options.sigma_px = o.sigma_px;
    const StatusOr<Triangulation> t =
        TriangulateOptimal(rig, *rig.left.Project(p_in_left),
                           *rig.right.Project(rig.right_from_left * p_in_left), options);
    ASSERT_TRUE(t.ok()) << t.status().ToString();
    const Eigen::Matrix3d rig_from_left = left_from_rig.Inverse().RotationMatrix();
    const Eigen::Vector3d sigma_in_rig =
        (rig_from_left * t->covariance_mm2 * rig_from_left.transpose()).diagonal().cwiseSqrt();
    EXPECT_NEAR(sigma_in_rig.x() / r.sigma_across_mm, 1.0, 1e-6) << baseline_mm;
    EXPECT_NEAR(sigma_in_rig.y() / r.sigma_vertical_mm, 1.0, 1e-6) << baseline_mm;
    EXPECT_NEAR(sigma_in_rig.z() / r.sigma_along_mm, 1.0, 1e-6) << baseline_mm;
  }
}

TEST(RigDesignDeathTest, RejectsAZeroDistance) {
  RigDesignOptions o;
  o.fov_mm = 90.0;
  EXPECT_DEATH(DesignRig(o), "distance_mm");
}

}  // namespace
}  // namespace tcpcal
