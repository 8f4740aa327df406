#include "tcpcal/calib/ceres_solve.h"

#include <ceres/solver.h>

namespace tcpcal {

Status SolveDenseProblem(ceres::Problem* problem, int max_iterations, const std::string& what) {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = max_iterations;
  // Tight, but not so tight that round-off at the optimum reads as invalid steps.
  options.function_tolerance = 1e-13;
  options.gradient_tolerance = 1e-13;
  options.parameter_tolerance = 1e-12;
  options.max_num_consecutive_invalid_steps = 20;
  options.logging_type = ceres::SILENT;
  options.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(options, problem, &summary);
  // Steps that round-off makes "invalid" at the optimum leave the best iterate in place.
  const bool stalled_at_optimum = summary.termination_type == ceres::FAILURE &&
                                  summary.iterations.size() > 1 &&
                                  summary.final_cost <= summary.initial_cost;
  if (!summary.IsSolutionUsable() && !stalled_at_optimum)
    return NotConverged(what + " failed: " + summary.message);
  if (summary.termination_type == ceres::NO_CONVERGENCE)
    return NotConverged(what + " did not converge in " + std::to_string(max_iterations) +
                        " iterations");
  return Status::Ok();
}

}  // namespace tcpcal
