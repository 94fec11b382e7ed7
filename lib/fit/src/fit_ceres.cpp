// The Ceres Levenberg-Marquardt solve of the fitting problem (`--solver ceres`): one cost function
// holding all N robustified residuals and their analytic N x 11 Jacobian, dense normal
// equations (Cholesky), bounds by
// Ceres' projected trust-region steps.
#include <algorithm>
#include <cmath>
#include <vector>

#include <ceres/ceres.h>

#include "fit_problem.h"

namespace sq::internal {
namespace {

class FitCostFunction : public ceres::CostFunction {
 public:
  explicit FitCostFunction(const FitProblem& problem) : problem_(problem) {
    set_num_residuals(static_cast<int>(FitResidualCount(problem)));
    mutable_parameter_block_sizes()->push_back(kFitParameterCount);
  }

  // Levenberg-Marquardt evaluates the residuals alone at a trial point and, when it accepts the
  // step, residuals and Jacobian at the same point again. The Jacobian is therefore always
  // computed with the residuals and kept for the next call: it adds a few multiplications per
  // point, where a second evaluation would repeat the eleven logs and exps per point that
  // dominate the fit's time (perf).
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const FitVector x = Eigen::Map<const FitVector>(parameters[0]);
    const bool want_jacobian = jacobians != nullptr && jacobians[0] != nullptr;
    if (!has_cache_ || x != cached_x_) {
      EvaluateFit(problem_, x, &residuals_, &jacobian_);
      cached_x_ = x;
      has_cache_ = true;
    }
    Eigen::Map<Eigen::VectorXd>(residuals, num_residuals()) = residuals_;
    if (want_jacobian) Eigen::Map<FitJacobian>(jacobians[0], num_residuals(), kFitParameterCount) = jacobian_;
    return residuals_.allFinite();
  }

 private:
  const FitProblem& problem_;
  mutable bool has_cache_ = false;
  mutable FitVector cached_x_;
  mutable Eigen::VectorXd residuals_;
  mutable FitJacobian jacobian_;
};

}  // namespace

SolveOutcome SolveWithCeres(const FitProblem& problem) {
  FitVector x = problem.start.cwiseMax(problem.lower).cwiseMin(problem.upper);
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem ceres_problem(problem_options);
  ceres_problem.AddResidualBlock(new FitCostFunction(problem), nullptr, x.data());
  for (int i = 0; i < kFitParameterCount; ++i) {
    ceres_problem.SetParameterLowerBound(x.data(), i, problem.lower[i]);
    ceres_problem.SetParameterUpperBound(x.data(), i, problem.upper[i]);
  }
  ceres::Solver::Options options;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  // The 11 x 11 normal equations J^T J + D instead of a QR of the N x 11 Jacobian: 11 % fewer
  // instructions for the whole fit (callgrind, 24 noisy 1,000-point views), the same Chamfer;
  // the Levenberg-Marquardt damping keeps the small system well conditioned.
  options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  options.max_num_iterations = problem.max_iterations;
  options.function_tolerance = problem.tolerance;
  options.gradient_tolerance = problem.tolerance * 1e-2;
  options.parameter_tolerance = problem.tolerance;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &ceres_problem, &summary);

  SolveOutcome out;
  out.status = ceres::TerminationTypeToString(summary.termination_type);
  out.iterations = static_cast<int>(summary.iterations.size()) - 1;
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.usable = summary.IsSolutionUsable() && x.allFinite();
  out.x = out.usable ? x : problem.start;
  out.cost = EvaluateFit(problem, out.x, nullptr, nullptr);
  return out;
}

}  // namespace sq::internal
