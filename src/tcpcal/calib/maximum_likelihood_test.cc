// The `ml` solver against the Cramer-Rao bound (Monte-Carlo, fixed seeds), its Jacobians against
// numeric differences, outlier rejection, degenerate designs, and the closed-form methods from
// pixels beside it. Geometry: the paper-2015 rig and the paper's 6 + 6 design.
#include "tcpcal/calib/maximum_likelihood.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <numbers>
#include <string>

#include "tcpcal/calib/cramer_rao_bound.h"
#include "tcpcal/calib/linear_method.h"
#include "tcpcal/calib/measurement_jacobian.h"
#include "tcpcal/calib/measurement_model.h"
#include "tcpcal/calib/paper_method.h"
#include "tcpcal/camera/testing/paper_rig.h"
#include "tcpcal/geometry/so3.h"
#include "tcpcal/sim/synthetic_scene.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

using ::testing::HasSubstr;
using testing::PaperRig;

SyntheticSceneOptions SceneOptions(double sigma_px, uint64_t seed) {
  SyntheticSceneOptions o;
  o.noise.sigma_px = sigma_px;
  o.noise.point_sigma_mm = 0.0;
  o.seed = seed;
  return o;
}

NoiseModel PixelNoise(double sigma_px) {
  NoiseModel n;
  n.sigma_px = sigma_px;
  return n;
}

TEST(MaximumLikelihood, EveryMethodIsExactOnNoiseFreePixels) {
  const SyntheticScene scene = SimulateTcpScene(PaperDesign(), SceneOptions(0.0, 1), &PaperRig());
  const NoiseModel noise = PixelNoise(0.1);
  const StatusOr<TcpEstimate> ml = EstimateTcpMaximumLikelihood(PaperRig(), scene.pixels, noise);
  const StatusOr<TcpEstimate> paper = EstimateTcpPaper(PaperRig(), scene.pixels, noise);
  const StatusOr<TcpEstimate> linear = EstimateTcpLinear(PaperRig(), scene.pixels, noise);
  for (const StatusOr<TcpEstimate>* e : {&ml, &paper, &linear}) {
    ASSERT_TRUE(e->ok()) << e->status().ToString();
    EXPECT_LT(((*e)->tcp_in_flange - scene.gt_tcp_in_flange).norm(), 1e-6)
        << TcpMethodName((*e)->method);
    EXPECT_LT(RotationDistance((*e)->sensor_from_base, scene.gt_sensor_from_base), 1e-9);
    EXPECT_LT((*e)->rms, 1e-6);
  }
  EXPECT_TRUE(ml->rejected_poses.empty());
  EXPECT_EQ(ml->poses_used.size(), 12u);
}

TEST(MaximumLikelihood, ThreeDVariantIsExactOnNoiseFreePoints) {
  SyntheticSceneOptions o;
  o.noise.point_sigma_mm = 0.0;
  o.noise.sigma_px = 0.0;
  const SyntheticScene scene = SimulateTcpScene(PaperDesign(), o, nullptr);
  const StatusOr<TcpEstimate> ml = EstimateTcpMaximumLikelihood(scene.points, NoiseModel());
  ASSERT_TRUE(ml.ok()) << ml.status().ToString();
  EXPECT_LT((ml->tcp_in_flange - scene.gt_tcp_in_flange).norm(), 1e-6);
  EXPECT_EQ(ml->residual_unit, "mm");
}

TEST(MaximumLikelihood, CostJacobianMatchesNumericDifferences) {
  const SyntheticScene scene = SimulateTcpScene(PaperDesign(), SceneOptions(0.1, 3), &PaperRig());
  Eigen::Matrix4d w = Eigen::Matrix4d::Identity() * 10.0;
  w(2, 0) = 0.7;  // a non-diagonal whitening, lower triangular like the solver's
  w(3, 1) = -0.4;
  const Eigen::Quaterniond q0 = scene.gt_sensor_from_base.rotation;
  std::vector<double> params = {q0.w(), q0.x(), q0.y(), q0.z()};
  for (int k = 0; k < 3; ++k) params.push_back(scene.gt_sensor_from_base.translation(k));
  for (int k = 0; k < 3; ++k) params.push_back(scene.gt_tcp_in_flange(k) + 0.3 * (k + 1));
  for (int pose : {0, 4, 9}) {
    const std::unique_ptr<ceres::CostFunction> cost =
        MakePixelCost(PaperRig(), scene.pixels[pose], w);
    const int sizes[3] = {4, 3, 3}, offsets[3] = {0, 4, 7};
    auto eval = [&](const std::vector<double>& x, double* r, double** jac) {
      const double* blocks[3] = {x.data(), x.data() + 4, x.data() + 7};
      return cost->Evaluate(blocks, r, jac);
    };
    double r[4];
    Eigen::Matrix<double, 4, 4, Eigen::RowMajor> j_q;
    Eigen::Matrix<double, 4, 3, Eigen::RowMajor> j_t, j_tcp;
    double* jac[3] = {j_q.data(), j_t.data(), j_tcp.data()};
    ASSERT_TRUE(eval(params, r, jac));
    for (int b = 0; b < 3; ++b) {
      for (int c = 0; c < sizes[b]; ++c) {
        // Central differences; steps sized to each block's scale (quaternion 1, mm 1e3).
        const double h = b == 0 ? 1e-7 : 1e-5;
        std::vector<double> plus = params, minus = params;
        plus[offsets[b] + c] += h;
        minus[offsets[b] + c] -= h;
        double rp[4], rm[4];
        ASSERT_TRUE(eval(plus, rp, nullptr));
        ASSERT_TRUE(eval(minus, rm, nullptr));
        for (int row = 0; row < 4; ++row) {
          const double numeric = (rp[row] - rm[row]) / (2.0 * h);
          const double analytic = b == 0 ? j_q(row, c) : (b == 1 ? j_t(row, c) : j_tcp(row, c));
          EXPECT_NEAR(analytic, numeric, 1e-5 * std::max(1.0, std::abs(numeric)))
              << "pose " << pose << " block " << b << " column " << c << " row " << row;
        }
      }
    }
  }
}

TEST(MaximumLikelihood, MeasurementJacobiansMatchNumericDifferences) {
  const SyntheticScene scene = SimulateTcpScene(PaperDesign(), SceneOptions(0.0, 3), &PaperRig());
  const StereoRigParams params(PaperRig());
  const CellAndTcp at{scene.gt_sensor_from_base, scene.gt_tcp_in_flange};
  NoiseModel noise = PixelNoise(0.1);
  noise.robot_sigma_mm = 0.05;
  noise.robot_sigma_deg = 0.01;
  for (int pose : {1, 7}) {
    const Rigid3& base_from_flange = scene.pixels[pose].base_from_flange;
    MeasurementJacobians<4> j;
    ASSERT_TRUE(PixelMeasurementJacobians(params, base_from_flange, at, &j));
    // The model in doubles, perturbed along each of the 9 parameters and 6 robot errors.
    auto predict = [&](const Eigen::Matrix<double, 15, 1>& d) {
      const Eigen::Quaterniond q =
          at.sensor_from_base.rotation * QuaternionFromRotationVector(d.segment<3>(0));
      const Rigid3 cell(q.normalized(), at.sensor_from_base.translation + d.segment<3>(3));
      const Eigen::Vector3d tcp = at.tcp_in_flange + d.segment<3>(6);
      const Eigen::Vector3d q_in_base =
          QuaternionFromRotationVector(d.segment<3>(9)) * (base_from_flange.rotation * tcp) +
          base_from_flange.translation + d.segment<3>(12);
      const Eigen::Vector3d p = cell * q_in_base;
      Eigen::Vector4d uv;
      uv << *PaperRig().left.Project(p), *PaperRig().right.Project(PaperRig().right_from_left * p);
      return uv;
    };
    for (int c = 0; c < 15; ++c) {
      const double h = (c < 3 || (c >= 9 && c < 12)) ? 1e-7 : 1e-5;
      Eigen::Matrix<double, 15, 1> d = Eigen::Matrix<double, 15, 1>::Zero();
      d(c) = h;
      const Eigen::Vector4d numeric = (predict(d) - predict(-d)) / (2.0 * h);
      const Eigen::Vector4d analytic =
          c < 9 ? Eigen::Vector4d(j.d_params.col(c)) : Eigen::Vector4d(j.d_robot.col(c - 9));
      EXPECT_LT((analytic - numeric).norm(), 1e-5 * std::max(1.0, numeric.norm()))
          << "column " << c;
    }
    // The analytic covariance (Camera::Project's Jacobians) agrees with the autodiff one.
    const Eigen::Matrix4d autodiff_cov =
        Eigen::Matrix4d::Identity() * 0.01 +
        j.d_robot * RobotPoseCovariance(noise) * j.d_robot.transpose();
    const Eigen::Matrix4d cov = *PixelSampleCovariance(
        PaperRig(), scene.pixels[pose], at.sensor_from_base, at.tcp_in_flange, noise);
    EXPECT_LT((cov - autodiff_cov).norm(), 1e-9 * cov.norm());
  }
}

struct MonteCarloResult {
  double rms_error_mm = 0.0;      // sqrt(mean |Pe - gt|^2)
  double mean_reported_mm = 0.0;  // sqrt(mean trace(reported covariance))
  Eigen::Vector3d empirical_sigma = Eigen::Vector3d::Zero();
  Eigen::Vector3d reported_sigma = Eigen::Vector3d::Zero();
};

struct Accumulator {
  int n = 0;
  double sum_sq = 0.0, sum_trace = 0.0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum_sq_axis = Eigen::Vector3d::Zero(),
                  sum_var = Eigen::Vector3d::Zero();
  void Add(const Eigen::Vector3d& err, const Eigen::Matrix3d& cov) {
    ++n;
    sum_sq += err.squaredNorm();
    sum_trace += cov.trace();
    sum += err;
    sum_sq_axis += err.cwiseProduct(err);
    sum_var += cov.diagonal();
  }
  MonteCarloResult Result() const {
    MonteCarloResult r;
    r.rms_error_mm = std::sqrt(sum_sq / n);
    r.mean_reported_mm = std::sqrt(sum_trace / n);
    const Eigen::Vector3d mean = sum / n;
    r.empirical_sigma = (sum_sq_axis / n - mean.cwiseProduct(mean)).cwiseSqrt();
    r.reported_sigma = (sum_var / n).cwiseSqrt();
    return r;
  }
};

TEST(MaximumLikelihood, MonteCarloAttainsTheCramerRaoBound) {
  const double sigma_px = 0.1;
  const NoiseModel noise = PixelNoise(sigma_px);
  const TcpDesign design = PaperDesign();
  const SyntheticScene gt = SimulateTcpScene(design, SceneOptions(0.0, 1), &PaperRig());
  const StatusOr<Matrix9d> crlb = CramerRaoBound(
      PaperRig(), design.base_from_flange, {gt.gt_sensor_from_base, gt.gt_tcp_in_flange}, noise);
  ASSERT_TRUE(crlb.ok()) << crlb.status().ToString();
  const double crlb_mm = std::sqrt(crlb->block<3, 3>(kTcpIndex, kTcpIndex).trace());

  Accumulator ml, paper, linear;
  const int trials = 200;
  int rejections = 0;
  for (int t = 0; t < trials; ++t) {
    const SyntheticScene scene =
        SimulateTcpScene(design, SceneOptions(sigma_px, 5000 + t), &PaperRig());
    const StatusOr<TcpEstimate> e = EstimateTcpMaximumLikelihood(PaperRig(), scene.pixels, noise);
    ASSERT_TRUE(e.ok()) << e.status().ToString();
    rejections += static_cast<int>(e->rejected_poses.size());
    ml.Add(e->tcp_in_flange - scene.gt_tcp_in_flange, e->tcp_covariance_mm2);
    // The closed-form methods beside it (their sandwich covariance from the first trials only,
    // to keep the test fast: it hardly varies).
    PaperMethodOptions po;
    po.compute_covariance = t < 20;
    LinearMethodOptions lo;
    lo.compute_covariance = t < 20;
    const StatusOr<TcpEstimate> p = EstimateTcpPaper(PaperRig(), scene.pixels, noise, po);
    const StatusOr<TcpEstimate> l = EstimateTcpLinear(PaperRig(), scene.pixels, noise, lo);
    ASSERT_TRUE(p.ok() && l.ok());
    if (t < 20) {
      paper.Add(p->tcp_in_flange - scene.gt_tcp_in_flange, p->tcp_covariance_mm2);
      linear.Add(l->tcp_in_flange - scene.gt_tcp_in_flange, l->tcp_covariance_mm2);
    }
  }
  const MonteCarloResult m = ml.Result();
  std::printf("CRLB sqrt(trace) of the TCP: %.5f mm (sigma_px %.2f, %d trials)\n", crlb_mm,
              sigma_px, trials);
  std::printf("ml:     RMS error %.5f mm (%.3f x CRLB), reported %.5f mm, rejected %d poses\n",
              m.rms_error_mm, m.rms_error_mm / crlb_mm, m.mean_reported_mm, rejections);
  std::printf("        sigma per axis empirical [%.5f %.5f %.5f] reported [%.5f %.5f %.5f]\n",
              m.empirical_sigma.x(), m.empirical_sigma.y(), m.empirical_sigma.z(),
              m.reported_sigma.x(), m.reported_sigma.y(), m.reported_sigma.z());
  const MonteCarloResult pr = paper.Result(), lr = linear.Result();
  std::printf("paper:  RMS error %.5f mm (%.3f x CRLB, 20 trials), sandwich sigma %.5f mm\n",
              pr.rms_error_mm, pr.rms_error_mm / crlb_mm, pr.mean_reported_mm);
  std::printf("linear: RMS error %.5f mm (%.3f x CRLB, 20 trials), sandwich sigma %.5f mm\n",
              lr.rms_error_mm, lr.rms_error_mm / crlb_mm, lr.mean_reported_mm);

  EXPECT_LE(m.rms_error_mm, 1.10 * crlb_mm);
  // Reported sigma against the empirical spread: sqrt(trace) within 15 %.
  EXPECT_NEAR(m.mean_reported_mm / m.rms_error_mm, 1.0, 0.15);
  // And the reported sigma is the bound itself (the estimate is efficient here).
  EXPECT_NEAR(m.mean_reported_mm / crlb_mm, 1.0, 0.05);
}

TEST(MaximumLikelihood, RobotNoiseIsPropagatedHonestly) {
  NoiseModel noise = PixelNoise(0.1);
  noise.robot_sigma_mm = 0.02;
  noise.robot_sigma_deg = 0.005;
  const TcpDesign design = PaperDesign();
  const SyntheticScene gt = SimulateTcpScene(design, SceneOptions(0.0, 1), &PaperRig());
  const StatusOr<Matrix9d> crlb = CramerRaoBound(
      PaperRig(), design.base_from_flange, {gt.gt_sensor_from_base, gt.gt_tcp_in_flange}, noise);
  ASSERT_TRUE(crlb.ok());
  const double crlb_mm = std::sqrt(crlb->block<3, 3>(kTcpIndex, kTcpIndex).trace());
  Accumulator ml;
  const int trials = 200;
  for (int t = 0; t < trials; ++t) {
    SyntheticSceneOptions o = SceneOptions(0.1, 9000 + t);
    o.noise.robot_sigma_mm = noise.robot_sigma_mm;
    o.noise.robot_sigma_deg = noise.robot_sigma_deg;
    const SyntheticScene scene = SimulateTcpScene(design, o, &PaperRig());
    const StatusOr<TcpEstimate> e = EstimateTcpMaximumLikelihood(PaperRig(), scene.pixels, noise);
    ASSERT_TRUE(e.ok()) << e.status().ToString();
    ml.Add(e->tcp_in_flange - scene.gt_tcp_in_flange, e->tcp_covariance_mm2);
  }
  const MonteCarloResult m = ml.Result();
  std::printf("robot noise: CRLB %.5f mm, ml RMS %.5f mm, reported %.5f mm\n", crlb_mm,
              m.rms_error_mm, m.mean_reported_mm);
  EXPECT_LE(m.rms_error_mm, 1.10 * crlb_mm);
  EXPECT_NEAR(m.mean_reported_mm / m.rms_error_mm, 1.0, 0.15);
}

TEST(MaximumLikelihood, RejectsTwoGrossOutliersAmongFourteen) {
  const double sigma_px = 0.1;
  const NoiseModel noise = PixelNoise(sigma_px);
  PaperDesignOptions po;
  po.num_tilts = 8;  // 6 + 8 = 14 poses
  const TcpDesign design = PaperDesign(po);
  // The bound for the 12 poses that remain.
  TcpDesign clean = design;
  const int bad[2] = {3, 10};
  clean.base_from_flange.erase(clean.base_from_flange.begin() + bad[1]);
  clean.base_from_flange.erase(clean.base_from_flange.begin() + bad[0]);
  const SyntheticScene gt = SimulateTcpScene(design, SceneOptions(0.0, 1), &PaperRig());
  const StatusOr<Matrix9d> crlb = CramerRaoBound(
      PaperRig(), clean.base_from_flange, {gt.gt_sensor_from_base, gt.gt_tcp_in_flange}, noise);
  ASSERT_TRUE(crlb.ok());
  const double crlb_mm = std::sqrt(crlb->block<3, 3>(kTcpIndex, kTcpIndex).trace());
  Accumulator acc;
  const int trials = 40;
  for (int t = 0; t < trials; ++t) {
    SyntheticScene scene = SimulateTcpScene(design, SceneOptions(sigma_px, 700 + t), &PaperRig());
    // Gross errors: a wrong blob in the left image, a robot that reported a stale pose.
    scene.pixels[bad[0]].uv_left += Eigen::Vector2d(25.0, -18.0);
    scene.pixels[bad[1]].base_from_flange.translation += Eigen::Vector3d(0.0, 3.0, -2.0);
    const StatusOr<TcpEstimate> e = EstimateTcpMaximumLikelihood(PaperRig(), scene.pixels, noise);
    ASSERT_TRUE(e.ok()) << e.status().ToString();
    ASSERT_EQ(e->rejected_poses.size(), 2u) << "trial " << t;
    EXPECT_THAT(e->rejected_poses,
                ::testing::UnorderedElementsAre(scene.pixels[bad[0]].id, scene.pixels[bad[1]].id));
    // Named by the robust start (a gross outlier, robust_start.h) or by the outlier test.
    bool named = false;
    for (const std::string& w : e->warnings)
      named = named || w.find("rejected pose " + scene.pixels[bad[0]].id + " as a") == 0;
    EXPECT_TRUE(named);
    acc.Add(e->tcp_in_flange - scene.gt_tcp_in_flange, e->tcp_covariance_mm2);
  }
  const MonteCarloResult m = acc.Result();
  std::printf("outliers: RMS %.5f mm vs CRLB(12 poses) %.5f mm\n", m.rms_error_mm, crlb_mm);
  EXPECT_LE(m.rms_error_mm, 1.5 * crlb_mm);
}

// Two tilts with pose-row errors of 0.08 mm (about 15 sigma of their pixels, far within the
// robust start's 2 mm floor): together they make a trend with the pose's rotation, which must
// not be taken for a robot's systematic error (that makes the outlier test look only for gross
// outliers, and both would be kept). Measured: both rejected in 16 of these 20 trials; 0 of 20
// when the trend had to survive leaving out only the one worst-fitting pose.
TEST(MaximumLikelihood, TwoModerateErrorsInTiltsAreNotTakenForASystematicError) {
  const double sigma_px = 0.05;
  const NoiseModel noise = PixelNoise(sigma_px);
  int both = 0;
  const int trials = 20;
  for (int t = 0; t < trials; ++t) {
    SyntheticScene scene =
        SimulateTcpScene(PaperDesign(), SceneOptions(sigma_px, 900 + t), &PaperRig());
    PixelSample& a = scene.pixels[7];
    PixelSample& b = scene.pixels[9];
    a.base_from_flange.translation += Eigen::Vector3d(0.08, 0.0, 0.0);
    b.base_from_flange.translation += Eigen::Vector3d(0.0, -0.08, 0.0);
    const StatusOr<TcpEstimate> e = EstimateTcpMaximumLikelihood(PaperRig(), scene.pixels, noise);
    ASSERT_TRUE(e.ok()) << e.status().ToString();
    const auto rejected = [&](const std::string& id) {
      return std::find(e->rejected_poses.begin(), e->rejected_poses.end(), id) !=
             e->rejected_poses.end();
    };
    both += e->rejected_poses.size() == 2u && rejected(a.id) && rejected(b.id);
  }
  EXPECT_GE(both, 14);
}

TEST(MaximumLikelihood, DegenerateDesignsAreRefusedWithTheFix) {
  const NoiseModel noise = PixelNoise(0.1);
  auto ml_status = [&](const TcpDesign& design, SyntheticSceneOptions o = SceneOptions(0.1, 2)) {
    const SyntheticScene scene = SimulateTcpScene(design, o, &PaperRig());
    return EstimateTcpMaximumLikelihood(PaperRig(), scene.pixels, noise).status();
  };
  {  // too few poses
    PaperDesignOptions o;
    o.num_translations = 2;
    o.num_tilts = 2;
    const Status s = ml_status(PaperDesign(o));
    EXPECT_EQ(s.code(), StatusCode::kDegenerate);
    EXPECT_THAT(s.message(), HasSubstr("too few poses: have 4, need 5"));
  }
  {  // all tilts about one axis (flange X), translations fine
    PaperDesignOptions o;
    o.num_tilts = 0;
    TcpDesign design = PaperDesign(o);
    const Rigid3& ref = o.reference_base_from_flange;
    const Eigen::Vector3d pivot = ref * o.nominal_tcp_in_flange;
    for (double deg : {12.0, -12.0, 25.0, -25.0}) {
      const Eigen::Quaterniond q =
          (ref.rotation * QuaternionFromRotationVector(Eigen::Vector3d(deg * kDegToRad, 0, 0)))
              .normalized();
      design.base_from_flange.push_back(Rigid3(q, pivot - q * o.nominal_tcp_in_flange));
      design.kinds.push_back(PoseKind::kOrientation);
    }
    const Status s = ml_status(design);
    EXPECT_EQ(s.code(), StatusCode::kDegenerate);
    EXPECT_THAT(s.message(), HasSubstr("add a tilt about the tool's Y axis"));
  }
  {  // collinear motion: translations along base X only, tilts pivoting about the true TCP
    PaperDesignOptions o;
    o.num_translations = 2;
    o.nominal_tcp_in_flange = SyntheticSceneOptions().gt_tcp_in_flange;
    TcpDesign design = PaperDesign(o);
    const Rigid3& ref = o.reference_base_from_flange;
    for (double dx : {30.0, -30.0}) {
      design.base_from_flange.push_back(
          Rigid3(ref.rotation, ref.translation + Eigen::Vector3d(dx, 0, 0)));
      design.kinds.push_back(PoseKind::kTranslation);
    }
    const Status s = ml_status(design);
    EXPECT_EQ(s.code(), StatusCode::kDegenerate) << s.ToString();
    EXPECT_THAT(s.message(), HasSubstr("collinear"));
    EXPECT_THAT(s.message(), HasSubstr("add a move along base Y"));
  }
  {  // tilts only, pivoting about a point 0.25 mm from the true TCP: the target barely moves
    PaperDesignOptions o;
    o.num_translations = 0;
    o.num_tilts = 12;
    o.nominal_tcp_in_flange =
        SyntheticSceneOptions().gt_tcp_in_flange + Eigen::Vector3d(0.15, 0.1, 0.17);
    const Status s = ml_status(PaperDesign(o));
    EXPECT_EQ(s.code(), StatusCode::kDegenerate) << s.ToString();
    EXPECT_THAT(s.message(), HasSubstr("the target moves only"));
    EXPECT_THAT(s.message(), HasSubstr("Add pure translations"));
    // The same tilts about a pivot 30 mm up the tool move the target enough.
    o.nominal_tcp_in_flange = SyntheticSceneOptions().gt_tcp_in_flange - Eigen::Vector3d(0, 0, 30);
    EXPECT_TRUE(ml_status(PaperDesign(o)).ok()) << ml_status(PaperDesign(o)).ToString();
  }
  {  // static data
    TcpDesign design;
    for (int i = 0; i < 12; ++i) {
      design.base_from_flange.push_back(PaperDesignOptions().reference_base_from_flange);
      design.kinds.push_back(std::nullopt);
    }
    const Status s = ml_status(design);
    EXPECT_EQ(s.code(), StatusCode::kDegenerate);
    EXPECT_THAT(s.message(), HasSubstr("static data"));
  }
  {  // NaN pixels
    SyntheticScene scene = SimulateTcpScene(PaperDesign(), SceneOptions(0.1, 2), &PaperRig());
    scene.pixels[5].uv_right.x() = std::numeric_limits<double>::quiet_NaN();
    const Status s = EstimateTcpMaximumLikelihood(PaperRig(), scene.pixels, noise).status();
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(s.message(), HasSubstr("pose 6"));
  }
}

TEST(MaximumLikelihood, WeakTiltsWarnWithTheFix) {
  PaperDesignOptions o;
  o.tilt_deg = 3.0;  // far too small a tilt
  const SyntheticScene scene = SimulateTcpScene(PaperDesign(o), SceneOptions(0.1, 4), &PaperRig());
  const StatusOr<TcpEstimate> e =
      EstimateTcpMaximumLikelihood(PaperRig(), scene.pixels, PixelNoise(0.1));
  ASSERT_TRUE(e.ok()) << e.status().ToString();
  bool warned = false;
  for (const std::string& w : e->warnings)
    warned = warned || (w.find("weakly determined") != std::string::npos &&
                        w.find("add a tilt about the tool's") != std::string::npos);
  EXPECT_TRUE(warned);
}

TEST(MaximumLikelihood, ObservabilityOfThePaperDesignIsGood) {
  const SyntheticScene scene = SimulateTcpScene(PaperDesign(), SceneOptions(0.0, 1), nullptr);
  const StatusOr<ObservabilityReport> r = AnalyzeObservability(
      scene.gt_base_from_flange, scene.gt_sensor_from_base, scene.gt_tcp_in_flange, false);
  ASSERT_TRUE(r.ok());
  std::printf("paper design DOP [%.3f %.3f %.3f]\n", r->tcp_dop(0), r->tcp_dop(1), r->tcp_dop(2));
  EXPECT_LT(r->tcp_dop(0), ObservabilityOptions().weak_dop);
  EXPECT_TRUE(r->warnings.empty());
}

}  // namespace
}  // namespace tcpcal
