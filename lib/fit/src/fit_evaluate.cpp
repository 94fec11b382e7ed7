#include <algorithm>
#include <cmath>

#include "fit_coverage.h"
#include "fit_problem.h"
#include "sq/fit/fit_support.h"

namespace sq::internal {

Eigen::Index FitResidualCount(const FitProblem& problem) {
  return static_cast<Eigen::Index>(problem.points->size()) + 3 +
         (problem.coverage != nullptr ? static_cast<Eigen::Index>(problem.coverage->active_count()) : 0);
}

double EvaluateFit(const FitProblem& problem, const FitVector& x, Eigen::VectorXd* residuals,
                   FitJacobian* jacobian) {
  const std::vector<Vector3d>& q = *problem.points;
  const Eigen::Index n = static_cast<Eigen::Index>(q.size());
  const double weight = 1.0 / std::sqrt(static_cast<double>(n));
  problem.point_evaluations += q.size();
  const Eigen::Index rows = FitResidualCount(problem);
  if (residuals != nullptr) residuals->resize(rows);
  if (jacobian != nullptr) jacobian->resize(rows, kFitParameterCount);
  double sum = 0.0;
  const FitFrame frame(x);
  // Point i's raw residual r and row: weighted, robustified, scaled by 1 / sqrt(N), stored.
  auto store = [&](Eigen::Index i, double r, FitJacobianRow* row) {
    if (!problem.weights.empty()) {
      r *= problem.weights[static_cast<std::size_t>(i)];
      if (row != nullptr) *row *= problem.weights[static_cast<std::size_t>(i)];
    }
    RobustifyResidual(problem.loss, problem.loss_scale, &r, row);
    r *= weight;
    sum += r * r;
    if (residuals != nullptr) (*residuals)[i] = r;
    if (row != nullptr) jacobian->row(i) = weight * *row;
  };
  // The same for a batch of robustified residuals and rows from index b (the Cauchy loss
  // applied by CauchyBatch).
  auto store_robustified = [&](Eigen::Index b, int count, const double* r, const FitBatchJacobian* rows) {
    for (int t = 0; t < count; ++t) {
      const double rt = r[t] * weight;
      sum += rt * rt;
      if (residuals != nullptr) (*residuals)[b + t] = rt;
    }
    if (rows != nullptr) jacobian->middleRows(b, count) = weight * rows->topRows(count);
  };
  FitJacobianRow row;
  if (problem.cost == FitCost::kFe1) {
    double batch_r[kFitBatch];
    FitBatchJacobian batch_j;
    for (Eigen::Index b = 0; b < n; b += kFitBatch) {
      const int count = static_cast<int>(std::min<Eigen::Index>(kFitBatch, n - b));
      FitBatchJacobian* batch_rows = jacobian != nullptr ? &batch_j : nullptr;
      Fe1ResidualBatch(frame, &q[static_cast<std::size_t>(b)], count, batch_r, batch_rows);
      if (problem.loss == FitLoss::kCauchy) {
        for (int t = 0; t < count && !problem.weights.empty(); ++t) {
          const double w = problem.weights[static_cast<std::size_t>(b + t)];
          batch_r[t] *= w;
          if (batch_rows != nullptr) batch_j.row(t) *= w;
        }
        CauchyBatch(problem.loss_scale, count, batch_r, batch_rows);
        store_robustified(b, count, batch_r, batch_rows);
        continue;
      }
      for (int t = 0; t < count; ++t) {
        if (jacobian != nullptr) row = batch_j.row(t);
        store(b + t, batch_r[t], jacobian != nullptr ? &row : nullptr);
      }
    }
  } else {
    // kEuclidean is the radial residual with a frozen per-point factor.
    const FitCost form = problem.cost == FitCost::kEuclidean ? FitCost::kRadial : problem.cost;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double r = FitResidual(form, frame, q[static_cast<std::size_t>(i)], jacobian != nullptr ? &row : nullptr);
      store(i, r, jacobian != nullptr ? &row : nullptr);
    }
  }
  // The size prior: sqrt(lambda) (a1 + a2 + a3) / 3.
  const double root = std::sqrt(problem.size_penalty);
  const double r = root * x.segment<3>(kFitSize).sum() / 3.0;
  sum += r * r;
  if (residuals != nullptr) (*residuals)[n] = r;
  if (jacobian != nullptr) {
    jacobian->row(n).setZero();
    jacobian->row(n).segment<3>(kFitSize).setConstant(root / 3.0);
  }
  // The support plane: a one-sided quadratic penalty mu min(0, g)^2 on the lowest point's height.
  double plane_r = 0.0;
  FitJacobianRow plane_row = FitJacobianRow::Zero();
  if (problem.plane.has_value()) {
    const double g = LowestPointHeight(x, *problem.plane, jacobian != nullptr ? &plane_row : nullptr);
    const double root_mu = std::sqrt(problem.plane_weight);
    if (g < 0.0 || problem.plane_touch) {
      plane_r = root_mu * g;
      plane_row *= root_mu;
    } else {
      plane_row.setZero();
    }
  }
  sum += plane_r * plane_r;
  if (residuals != nullptr) (*residuals)[n + 1] = plane_r;
  if (jacobian != nullptr) jacobian->row(n + 1) = plane_row;
  // The hidden-depth bound: a one-sided penalty mu min(0, v . t - h0)^2 on the centre t.
  double depth_r = 0.0;
  FitJacobianRow depth_row = FitJacobianRow::Zero();
  if (problem.depth_weight > 0.0) {
    const double g = problem.depth_direction.dot(x.segment<3>(kFitCenter)) - problem.depth_floor;
    if (g < 0.0) {
      const double root_mu = std::sqrt(problem.depth_weight);
      depth_r = root_mu * g;
      depth_row.segment<3>(kFitCenter) = root_mu * problem.depth_direction.transpose();
    }
  }
  sum += depth_r * depth_r;
  if (residuals != nullptr) (*residuals)[n + 2] = depth_r;
  if (jacobian != nullptr) jacobian->row(n + 2) = depth_row;
  if (problem.coverage != nullptr) sum += problem.coverage->Evaluate(frame, n + 3, residuals, jacobian);
  return sum;
}

std::vector<double> EuclideanWeights(const std::vector<Vector3d>& points, const FitVector& x) {
  const FitFrame frame(x);
  std::vector<double> w(points.size(), 1.0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Vector3d p = frame.rotation.transpose() * (points[i] - frame.center);
    const double norm = p.norm();
    if (!(norm > 0.0)) continue;
    const Vector3d on_surface = RadialSurfacePoint(frame.size, frame.epsilon, p);
    const Vector3d n = SurfaceNormal(frame.size, frame.epsilon, on_surface);
    const double c = std::abs(n.dot(p) / norm);
    w[i] = std::isfinite(c) ? std::clamp(c, 0.1, 1.0) : 1.0;
  }
  return w;
}

}  // namespace sq::internal
