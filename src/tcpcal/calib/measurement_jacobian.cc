#include "tcpcal/calib/measurement_jacobian.h"

#include <ceres/autodiff_cost_function.h>
#include <ceres/rotation.h>

#include "tcpcal/util/check.h"

namespace tcpcal {
namespace {

// The prediction as a function of (dtheta, T0, Pe, robot) around a fixed R0: R0 * Exp(dtheta).
template <int N>
struct LocalModel {
  const StereoRigParams* rig = nullptr;  // nullptr: point model (N = 3)
  Rigid3 base_from_flange;
  Eigen::Quaterniond r0;

  template <typename T>
  bool operator()(const T* dtheta, const T* t0, const T* tcp, const T* robot, T* out) const {
    T q_delta[4], q0[4], q[4];
    ceres::AngleAxisToQuaternion(dtheta, q_delta);
    q0[0] = T(r0.w()), q0[1] = T(r0.x()), q0[2] = T(r0.y()), q0[3] = T(r0.z());
    ceres::QuaternionProduct(q0, q_delta, q);
    T p[3];
    PredictTcpInSensor(base_from_flange, q, t0, tcp, robot, p);
    if constexpr (N == 3) {
      for (int k = 0; k < 3; ++k) out[k] = p[k];
      return true;
    } else {
      return ProjectStereo(*rig, p, out);
    }
  }
};

template <int N>
bool Evaluate(const StereoRigParams* rig, const Rigid3& base_from_flange, const CellAndTcp& at,
              MeasurementJacobians<N>* out) {
  auto* model = new LocalModel<N>{rig, base_from_flange, at.sensor_from_base.rotation};
  ceres::AutoDiffCostFunction<LocalModel<N>, N, 3, 3, 3, 6> cost(model);
  const double dtheta[3] = {0.0, 0.0, 0.0};
  const double robot[6] = {0, 0, 0, 0, 0, 0};
  const double* params[4] = {dtheta, at.sensor_from_base.translation.data(),
                             at.tcp_in_flange.data(), robot};
  Eigen::Matrix<double, N, 3, Eigen::RowMajor> j_rot, j_t, j_tcp;
  Eigen::Matrix<double, N, 6, Eigen::RowMajor> j_robot;
  double* jacobians[4] = {j_rot.data(), j_t.data(), j_tcp.data(), j_robot.data()};
  if (!cost.Evaluate(params, out->prediction.data(), jacobians)) return false;
  out->d_params << j_rot, j_t, j_tcp;
  out->d_robot = j_robot;
  return true;
}

}  // namespace

bool PixelMeasurementJacobians(const StereoRigParams& rig, const Rigid3& base_from_flange,
                               const CellAndTcp& at, MeasurementJacobians<4>* out) {
  return Evaluate<4>(&rig, base_from_flange, at, out);
}

void PointMeasurementJacobians(const Rigid3& base_from_flange, const CellAndTcp& at,
                               MeasurementJacobians<3>* out) {
  TCPCAL_CHECK(Evaluate<3>(nullptr, base_from_flange, at, out));
}

}  // namespace tcpcal
