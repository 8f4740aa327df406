// Kinematic errors of one size for every joint parameter of the simulated robot.
#pragma once

#include "tcpcal/sim/simulation.h"
#include "tcpcal/util/units.h"

namespace tcpcal::testing {

// Makes the simulated robot's true kinematics differ from its nominal model (docs/formats.md,
// the simulator's noise): DH lengths ~N(0, length_mm), twists and joint zeros ~N(0, angle_deg);
// both 0: an exact model.
inline void SetKinematicErrors(double length_mm, double angle_deg, SimulationOptions* options) {
  options->kinematic_errors = length_mm > 0.0 || angle_deg > 0.0;
  options->kinematic_error_sizes.length_sigma_mm = length_mm;
  options->kinematic_error_sizes.twist_sigma_rad = angle_deg * kDegToRad;
  options->kinematic_error_sizes.joint_zero_sigma_rad = angle_deg * kDegToRad;
}

}  // namespace tcpcal::testing
