// bench/misfit_power_dump: the raw material for studies of the misfit test's power
// (docs/solvers.md, "The misfit test and the predicted wander"). Not a table: per trial of the
// paper's design (bench/functional_accuracy's, `ml` with the declared noise model) it prints
//   T seed chi2 dof flagged poses_used
// and per triangulated pose, at ml's estimate,
//   P id {r_a, J_a (9), W_a R_sb (3)} for a = x, y, z, then q_wxyz (4), t_mm (3)
// with r the whitened 3-D residual (W the whitening of PointSampleCovariance), J its Jacobian in
// (dtheta, T0, Pe) and W R_sb the whitened sensor_from_base rotation (the Jacobian of a flange
// position error in the base frame), q and t the reported base_from_flange: enough to compute
// any score test of an alternative linear in the pose (e.g. M w_i + N dt_i) offline.
//
// Usage: misfit_power_dump FIRST_SEED COUNT LENGTH_MM ANGLE_DEG CENTRE_SIGMA_PX REPEATABILITY
//        [TEST_RNG]
// REPEATABILITY 0 turns the robot's noise off (the noise model still declares 0.02 mm /
// 0.002 deg); TEST_RNG draws the centres as sim/functional_accuracy_test.cc does (seed + 77),
// else as bench/functional_accuracy does.
#include <Eigen/Core>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "tcpcal/calib/maximum_likelihood.h"
#include "tcpcal/calib/measurement_jacobian.h"
#include "tcpcal/calib/measurement_model.h"
#include "tcpcal/sim/simulation.h"
#include "tcpcal/sim/simulation_request.h"
#include "tcpcal/util/units.h"

namespace tcpcal {
namespace {

struct Request {
  std::uint64_t first_seed = 1;
  int count = 0;
  double length_mm = 0.0;
  double angle_deg = 0.0;
  double centre_sigma_px = 0.03;
  bool repeatability = true;
  bool test_rng = false;
};

void PrintPose(const PointSample& p, const CellAndTcp& at, const NoiseModel& noise) {
  const std::optional<Eigen::Matrix3d> w =
      WhiteningMatrix<3>(PointSampleCovariance(p, at.sensor_from_base, at.tcp_in_flange, noise));
  if (!w) return;
  MeasurementJacobians<3> m;
  PointMeasurementJacobians(p.base_from_flange, at, &m);
  const Eigen::Vector3d r = *w * (p.p_in_sensor - m.prediction);
  const Eigen::Matrix<double, 3, 9> j = *w * m.d_params;
  const Eigen::Matrix3d wr = *w * at.sensor_from_base.rotation.toRotationMatrix();
  std::printf("P %s", p.id.c_str());
  for (int a = 0; a < 3; ++a) {
    std::printf(" %.9g", r(a));
    for (int c = 0; c < 9; ++c) std::printf(" %.9g", j(a, c));
    for (int c = 0; c < 3; ++c) std::printf(" %.9g", wr(a, c));
  }
  const Eigen::Quaterniond& q = p.base_from_flange.rotation;
  const Eigen::Vector3d& t = p.base_from_flange.translation;
  std::printf(" %.12g %.12g %.12g %.12g %.12g %.12g %.12g\n", q.w(), q.x(), q.y(), q.z(), t.x(),
              t.y(), t.z());
}

void RunTrial(const Request& request, std::uint64_t seed) {
  // The simulation as `tcpcal simulate --seed S --kinematic-errors ...` asks for it.
  SimulationRequest r;
  r.seed = seed;
  r.kinematic_errors = request.length_mm > 0.0 || request.angle_deg > 0.0;
  r.kinematic_error_mm = request.length_mm;
  r.kinematic_error_deg = request.angle_deg;
  SimulationOptions o = ToSimulationOptions(r, [](const std::string& f) { return f; });
  o.render_images = false;
  NoiseModel noise;
  noise.sigma_px = 0.03;
  noise.robot_sigma_mm = o.repeatability.position_sigma_mm;
  noise.robot_sigma_deg = o.repeatability.rotation_sigma_rad * kRadToDeg;
  if (!request.repeatability) {
    o.repeatability.position_sigma_mm = 0.0;
    o.repeatability.rotation_sigma_rad = 0.0;
  }
  const StatusOr<SimulatedDataset> ds = Simulate(o);
  if (!ds.ok()) return;
  std::mt19937_64 rng(request.test_rng ? seed + 77 : seed * 31337 + 5);
  const std::vector<PixelSample> pixels = MeasuredCentres(*ds, request.centre_sigma_px, rng);
  const StatusOr<TcpEstimate> e = EstimateTcpMaximumLikelihood(ds->cell.rig, pixels, noise);
  const StatusOr<std::vector<PointSample>> points =
      TriangulatePixelSamples(ds->cell.rig, pixels, noise);
  if (!e.ok() || !points.ok()) return;
  std::printf("T %llu %.9g %d %d %zu\n", static_cast<unsigned long long>(seed), e->chi2, e->dof,
              e->misfit_factor > 0.0 ? 1 : 0, e->poses_used.size());
  for (const PointSample& p : *points) PrintPose(p, {e->sensor_from_base, e->tcp_in_flange}, noise);
}

int Main(int argc, char** argv) {
  if (argc != 7 && argc != 8) {
    std::fprintf(stderr,
                 "usage: %s FIRST_SEED COUNT LENGTH_MM ANGLE_DEG CENTRE_SIGMA_PX REPEATABILITY "
                 "[TEST_RNG]\n",
                 argv[0]);
    return 2;
  }
  Request request;
  request.first_seed = std::strtoull(argv[1], nullptr, 10);
  request.count = std::atoi(argv[2]);
  request.length_mm = std::atof(argv[3]);
  request.angle_deg = std::atof(argv[4]);
  request.centre_sigma_px = std::atof(argv[5]);
  request.repeatability = std::atoi(argv[6]) != 0;
  request.test_rng = argc == 8;
  for (int k = 0; k < request.count; ++k) RunTrial(request, request.first_seed + k);
  return 0;
}

}  // namespace
}  // namespace tcpcal

int main(int argc, char** argv) { return tcpcal::Main(argc, argv); }
