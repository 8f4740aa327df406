// One pose of the tool-frame solve: the pixels' Jacobians and the whitened cost's, against
// numeric differences. Geometry: the paper-2015 rig and the paper's 6 + 6 design.
#include "tcpcal/calib/tool_pose_cost.h"

#include <ceres/gradient_checker.h>
#include <ceres/manifold.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "tcpcal/camera/testing/paper_rig.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/sim/synthetic_tool_scene.h"

namespace tcpcal {
namespace {

using testing::PaperRig;

// A tip target at the TCP and two 20 mm away across the tool axis.
std::vector<ToolTarget> CrossOfThreeTargets() {
  return {{.id = "tip", .p_in_tool = Eigen::Vector3d(0, 0, 0)},
          {.id = "x", .p_in_tool = Eigen::Vector3d(20, 0, 0)},
          {.id = "y", .p_in_tool = Eigen::Vector3d(0, 20, 0)}};
}

// The paper design with a generic tool rotation, exact pixels.
ToolScene ExactPaperScene() {
  const TcpDesign design = PaperDesign();
  NoiseModel exact;
  exact.sigma_px = 0.0;
  exact.robot_sigma_mm = 0.0;
  exact.robot_sigma_deg = 0.0;
  return SimulateToolScene(PaperRig(), design, CrossOfThreeTargets(),
                           SyntheticSensorFromBase(design, SyntheticSceneOptions{}),
                           SyntheticFlangeFromTool(), exact, 1);
}

TEST(ToolPoseCost, PixelJacobiansMatchNumericDifferences) {
  const ToolScene scene = ExactPaperScene();
  const Rigid3& pose = scene.samples[8].base_from_flange;
  const Eigen::Vector3d p_in_tool(20, 0, 0);
  Eigen::Vector4d uv;
  Eigen::Matrix<double, 4, 12> d_params;
  Eigen::Matrix<double, 4, 6> d_robot;
  ASSERT_TRUE(PredictTargetPixels(StereoRigParams(PaperRig()), pose, scene.gt_sensor_from_base,
                                  scene.gt_flange_from_tool, p_in_tool, &uv, &d_params, &d_robot));
  auto predict = [&](const Rigid3& b, const Rigid3& s, const Rigid3& f) {
    Eigen::Vector4d out;
    EXPECT_TRUE(PredictTargetPixels(StereoRigParams(PaperRig()), b, s, f, p_in_tool, &out));
    return out;
  };
  const double h = 1e-6;
  for (int c = 0; c < 12; ++c) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d(c % 3) = h;
    Rigid3 s = scene.gt_sensor_from_base, f = scene.gt_flange_from_tool;
    Rigid3 s_minus = s, f_minus = f;
    if (c < 3) {
      s.rotation = Eigen::Quaterniond(s.RotationMatrix() * ExpSO3(d));
      s_minus.rotation = Eigen::Quaterniond(s_minus.RotationMatrix() * ExpSO3(-d));
    } else if (c < 6) {
      s.translation += d, s_minus.translation -= d;
    } else if (c < 9) {
      f.rotation = Eigen::Quaterniond(f.RotationMatrix() * ExpSO3(d));
      f_minus.rotation = Eigen::Quaterniond(f_minus.RotationMatrix() * ExpSO3(-d));
    } else {
      f.translation += d, f_minus.translation -= d;
    }
    const Eigen::Vector4d numeric =
        (predict(pose, s, f) - predict(pose, s_minus, f_minus)) / (2 * h);
    EXPECT_LT((numeric - d_params.col(c)).norm(), 1e-4 * (1.0 + numeric.norm())) << "column " << c;
  }
  for (int c = 0; c < 6; ++c) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d(c % 3) = h;
    Rigid3 plus = pose, minus = pose;
    if (c < 3) {
      plus.rotation = Eigen::Quaterniond(ExpSO3(d) * pose.RotationMatrix());
      minus.rotation = Eigen::Quaterniond(ExpSO3(-d) * pose.RotationMatrix());
    } else {
      plus.translation += d, minus.translation -= d;
    }
    const Eigen::Vector4d numeric =
        (predict(plus, scene.gt_sensor_from_base, scene.gt_flange_from_tool) -
         predict(minus, scene.gt_sensor_from_base, scene.gt_flange_from_tool)) /
        (2 * h);
    EXPECT_LT((numeric - d_robot.col(c)).norm(), 1e-4 * (1.0 + numeric.norm())) << "robot " << c;
  }
}

// The solver's cost, analytic Jacobians on the quaternion manifold, against Ceres' numeric
// differences (GradientChecker): every block, a pose seeing all three targets away from the optimum
// (so the residuals are not zero) and with a full lower-triangular whitening.
TEST(ToolPoseCost, CostJacobiansMatchNumericDifferences) {
  const ToolScene scene = ExactPaperScene();
  const ToolPixelSample& sample = scene.samples[8];
  ASSERT_EQ(sample.targets.size(), 3u);
  std::vector<Eigen::Vector3d> p_in_tool;
  Eigen::VectorXd measured(12);
  for (size_t k = 0; k < sample.targets.size(); ++k) {
    p_in_tool.push_back(CrossOfThreeTargets()[k].p_in_tool);
    measured.segment<4>(4 * static_cast<int>(k)) << sample.targets[k].uv_left,
        sample.targets[k].uv_right;
  }
  measured += Eigen::VectorXd::LinSpaced(12, -1.5, 2.0);  // off the optimum
  Eigen::MatrixXd whitening = Eigen::MatrixXd::Identity(12, 12) * 10.0;
  for (int r = 0; r < 12; ++r)
    for (int c = 0; c < r; ++c) whitening(r, c) = 0.3 * std::sin(1.0 + r + 2.0 * c);
  const std::unique_ptr<ceres::CostFunction> cost = MakeToolPoseCost(
      StereoRigParams(PaperRig()), sample.base_from_flange, p_in_tool, measured, whitening);
  ASSERT_EQ(cost->num_residuals(), 12);

  // Slightly off the truth, as the solver meets it.
  const Rigid3 s = scene.gt_sensor_from_base *
                   Rigid3::FromRotationVector(Eigen::Vector3d(0.01, -0.02, 0.005), {1, -2, 0.5});
  const Rigid3 f = scene.gt_flange_from_tool *
                   Rigid3::FromRotationVector(Eigen::Vector3d(-0.03, 0.01, 0.02), {0.3, 0.2, -1});
  const double q0[4] = {s.rotation.w(), s.rotation.x(), s.rotation.y(), s.rotation.z()};
  const double qft[4] = {f.rotation.w(), f.rotation.x(), f.rotation.y(), f.rotation.z()};
  const double* blocks[4] = {q0, s.translation.data(), qft, f.translation.data()};

  const ceres::QuaternionManifold quaternion;
  const std::vector<const ceres::Manifold*> manifolds = {&quaternion, nullptr, &quaternion,
                                                         nullptr};
  // The checker differentiates by Ridders' method, whose default first step
  // (ridders_relative_initial_step_size 1e-2) turns a quaternion far enough to put the targets
  // behind a camera.
  ceres::NumericDiffOptions numeric;
  numeric.ridders_relative_initial_step_size = 1e-4;
  const ceres::GradientChecker checker(cost.get(), &manifolds, numeric);
  ceres::GradientChecker::ProbeResults results;
  // Ridders' extrapolation agrees to ~1e-9 relative; a wrong term is off by far more (a 1e-4
  // relative error in one entry fails).
  EXPECT_TRUE(checker.Probe(blocks, 1e-6, &results)) << results.error_log;
  EXPECT_LT(results.maximum_relative_error, 1e-6);

  // The residuals are W (measured - predicted) with PredictTargetPixels' pixels.
  Eigen::VectorXd predicted(12);
  for (size_t k = 0; k < p_in_tool.size(); ++k) {
    Eigen::Vector4d uv;
    ASSERT_TRUE(PredictTargetPixels(StereoRigParams(PaperRig()), sample.base_from_flange, s, f,
                                    p_in_tool[k], &uv));
    predicted.segment<4>(4 * static_cast<int>(k)) = uv;
  }
  EXPECT_LT((results.residuals - whitening * (measured - predicted)).norm(), 1e-9);
}

}  // namespace
}  // namespace tcpcal
