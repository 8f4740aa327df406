// The one way calib's maximum-likelihood solvers run Ceres: tight tolerances on a small dense
// problem, silent, one thread, and the same reading of the summary (a solve that round-off
// stalls at the optimum is a success, not a failure).
#pragma once

#include <ceres/problem.h>

#include <string>

#include "tcpcal/util/status.h"

namespace tcpcal {

// Solves `problem` in place. kNotConverged naming `what` ("the maximum-likelihood solve") when
// Ceres fails or runs out of max_iterations.
Status SolveDenseProblem(ceres::Problem* problem, int max_iterations, const std::string& what);

}  // namespace tcpcal
