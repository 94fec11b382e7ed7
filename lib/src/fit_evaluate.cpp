#include <cmath>

#include "fit_problem.h"

namespace sq::internal {

double EvaluateFit(const FitProblem& problem, const FitVector& x, Eigen::VectorXd* residuals,
                   FitJacobian* jacobian) {
  const std::vector<Vector3d>& q = *problem.points;
  const Eigen::Index n = static_cast<Eigen::Index>(q.size());
  const double weight = 1.0 / std::sqrt(static_cast<double>(n));
  if (residuals != nullptr) residuals->resize(n);
  if (jacobian != nullptr) jacobian->resize(n, kFitParameterCount);
  double sum = 0.0;
  FitJacobianRow row;
  const FitFrame frame(x);
  for (Eigen::Index i = 0; i < n; ++i) {
    double r = FitResidual(problem.cost, frame, q[i], jacobian != nullptr ? &row : nullptr);
    RobustifyResidual(problem.loss, problem.loss_scale, &r, jacobian != nullptr ? &row : nullptr);
    r *= weight;
    sum += r * r;
    if (residuals != nullptr) (*residuals)[i] = r;
    if (jacobian != nullptr) jacobian->row(i) = weight * row;
  }
  return sum;
}

}  // namespace sq::internal
