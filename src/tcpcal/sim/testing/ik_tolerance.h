// How exactly the simulator's inverse kinematics reproduces a pose, for its tests.
#pragma once

namespace tcpcal::testing {

// IK converges to 1e-10 mm (IkOptions defaults); forward kinematics of ~1000 mm values rounds
// at ~1e-13 mm.
constexpr double kIkToleranceMm = 1e-9;

}  // namespace tcpcal::testing
