#include "tcpcal/robot/irb2400.h"
#include "tcpcal/util/units.h"

#include <cmath>

namespace tcpcal {
namespace {}  // namespace

SerialChainParameters Irb2400Parameters() {
  SerialChainParameters p;
  p.name = "ABB IRB 2400";
  p.convention = DhConvention::kStandard;
  //         a_mm  alpha_rad  d_mm   theta_offset_rad
  p.dh[0] = {100.0, -90 * kDegToRad, 615.0, 0.0};
  p.dh[1] = {705.0, 0.0, 0.0, -90 * kDegToRad};
  p.dh[2] = {135.0, -90 * kDegToRad, 0.0, 0.0};
  p.dh[3] = {0.0, 90 * kDegToRad, 755.0, 0.0};
  p.dh[4] = {0.0, -90 * kDegToRad, 0.0, 0.0};
  p.dh[5] = {0.0, 0.0, 85.0, 180 * kDegToRad};
  // The URDF's radian values (abb_irb2400_support), which are ABB's degree ranges rounded.
  p.controller_limits[0] = {-3.1416, 3.1416};
  p.controller_limits[1] = {-1.7453, 1.9199};
  p.controller_limits[2] = {-1.0472, 1.1345};
  p.controller_limits[3] = {-3.49, 3.49};
  p.controller_limits[4] = {-2.0944, 2.0944};
  p.controller_limits[5] = {-6.9813, 6.9813};
  p.controller_from_serial = Matrix6d::Identity();
  p.controller_from_serial(2, 1) = 1.0;  // q_controller_3 = q_serial_3 + q_serial_2
  return p;
}

SerialChain Irb2400() { return SerialChain(Irb2400Parameters()); }

Joints ControllerFromSerialJoints(const Joints& q_serial) {
  Joints q_controller = q_serial;
  q_controller[2] = q_serial[2] + q_serial[1];
  return q_controller;
}

Joints SerialFromControllerJoints(const Joints& q_controller) {
  Joints q_serial = q_controller;
  q_serial[2] = q_controller[2] - q_controller[1];
  return q_serial;
}

Joints SerialFromControllerDegrees(const Joints& q_controller_deg) {
  return SerialFromControllerJoints(q_controller_deg * kDegToRad);
}

Joints ControllerDegreesFromSerial(const Joints& q_serial) {
  return ControllerFromSerialJoints(q_serial) / kDegToRad;
}

}  // namespace tcpcal
