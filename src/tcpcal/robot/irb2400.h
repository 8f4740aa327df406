// The ABB IRB 2400 (e.g. /10, /16) as a SerialChain, with its parallel-linkage joint coupling.
//
// Geometry: the ROS-Industrial URDF abb_irb2400_support (joint origins in mm: J2 at
// (100, 0, 615), J3 +705 z, J4 +135 z, J5 +755 x, J6 +0, tool0 +85 x with rpy (0, pi/2, 0);
// axes z, y, y, x, y, x; /work/shared/reference.md). As a STANDARD DH table (serial joints,
// theta_i = q_serial_i + offset):
//
//   joint   a_mm   alpha_deg   d_mm   theta_offset_deg
//     1      100      -90       615          0
//     2      705        0         0        -90
//     3      135      -90         0          0
//     4        0       90       755          0
//     5        0      -90         0          0
//     6        0        0        85        180
//
// with base_from_frame0 = frame6_from_flange = identity. The 180 deg on joint 6 turns the last
// DH frame into tool0 (x down, z forward at zero). Every joint turns positively about the
// URDF's axis, so q_serial equals the URDF's joint vector. At all-zero joints tool0 is at
// [940, 0, 1455] mm with ABB quaternion [0.707107, 0, 0.707107, 0] (Ry(90 deg)).
//
// Joint 3 and the parallel linkage: the IRB 2400 drives its forearm through a parallelogram,
// so the controller's axis 3 sets the forearm's angle to the horizontal, not to the upper arm.
// Moving controller axis 2 alone keeps the forearm level. Hence
//   q_controller_3 = q_serial_3 + q_serial_2   (the other joints are equal),
// which is what the ROS-I ABB driver applies when J23_coupled is set (it sends
// angles[2] += angles[1] to the controller).
//
// Joint limits bound the CONTROLLER's joint values. The values are ABB's axis working ranges
// (J1 +-180, J2 -100..110, J3 -60..65, J4 +-200, J5 +-120, J6 +-400 deg), which the controller
// enforces on its own axis values. The ROS-I URDF copies the same numbers onto its serial
// joint_3, which is a simplification: with the coupling the serial q3 range is not a box.
// We keep the controller's reading because the controller is what refuses a move.
#pragma once

#include "tcpcal/robot/serial_chain.h"

namespace tcpcal {

// The nominal IRB 2400 chain (the table above; limits on controller joints).
SerialChainParameters Irb2400Parameters();
SerialChain Irb2400();

// The coupling alone, for callers that hold IRB 2400 controller values without a chain.
// Radians. q_controller_3 = q_serial_3 + q_serial_2.
Joints ControllerFromSerialJoints(const Joints& q_serial);
Joints SerialFromControllerJoints(const Joints& q_controller);

// The same with the controller's values in degrees (what the pendant and RAPID jointtarget
// show), the serial ones in radians.
Joints SerialFromControllerDegrees(const Joints& q_controller_deg);
Joints ControllerDegreesFromSerial(const Joints& q_serial);

}  // namespace tcpcal
