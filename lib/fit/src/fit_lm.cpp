// A small dense Levenberg-Marquardt for the 11 parameters of the fit with box bounds, the trust
// region of Ceres' LEVENBERG_MARQUARDT as the fit configures it (Jacobi column scaling fixed at the
// start, damping by the scaled diagonal of J^T J over the radius, Nielsen's radius update, bounds by
// projecting the step, an Armijo backtracking along the projected step, Ceres' function, parameter
// and projected-gradient tolerances).
// Not Ceres here: Ceres' per-evaluation bookkeeping (copying, NaN-filling and checking the N x 11
// Jacobian, the line search's extra gradient) was a quarter of a 1,000-point fit's instructions
// (callgrind, fit_bench BM_FitCeres/1000); the 11 x 11 normal equations here are formed once per
// accepted point.
#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

#include "fit_problem.h"

namespace sq::internal {
namespace {

using Matrix11 = Eigen::Matrix<double, kFitParameterCount, kFitParameterCount>;

// Ceres' defaults for the trust region (ceres::Solver::Options).
constexpr double kInitialRadius = 1e4;
constexpr double kMaxRadius = 1e16;
constexpr double kMinRadius = 1e-32;
constexpr double kMinDiagonal = 1e-6;
constexpr double kMaxDiagonal = 1e32;
constexpr double kMinRelativeDecrease = 1e-3;
constexpr int kMaxConsecutiveInvalidSteps = 5;
// The line search's sufficient decrease, contraction bounds, evaluations and least step.
constexpr double kSufficientDecrease = 1e-4;
constexpr double kMaxContraction = 1e-3;
constexpr double kMinContraction = 0.6;
constexpr int kMaxLineSearchEvaluations = 20;
constexpr double kMinStepSize = 1e-9;

// The objective's value (half the squared residual norm), residuals, Jacobian and gradient J^T r
// at one point; J^T J once the point is accepted (FormNormalMatrix: rejected trial points do not
// need it).
struct Linearisation {
  FitVector x;
  double cost = 0.0;  // half the squared norm, as Ceres' cost
  Eigen::VectorXd residuals;
  FitJacobian jacobian;
  Matrix11 jtj;
  FitVector gradient;
  bool valid = false;  // the residuals and the Jacobian are finite

  bool Evaluate(const FitProblem& problem, const FitVector& at) {
    x = at;
    cost = 0.5 * EvaluateFit(problem, x, &residuals, &jacobian);
    // A non-finite residual makes the cost non-finite, and a non-finite Jacobian entry the
    // gradient (inf x 0 is NaN): checking those two is checking every entry, without scanning the
    // N x 11 Jacobian again.
    gradient.noalias() = jacobian.transpose() * residuals;
    valid = std::isfinite(cost) && gradient.allFinite();
    return valid;
  }
  void FormNormalMatrix() {
    jtj.setZero();
    jtj.selfadjointView<Eigen::Lower>().rankUpdate(jacobian.transpose());
    jtj.triangularView<Eigen::StrictlyUpper>() = jtj.transpose();
  }
};

FitVector Clamp(const FitProblem& problem, const FitVector& x) {
  return x.cwiseMax(problem.lower).cwiseMin(problem.upper);
}

// The minimiser over [lo, hi] of the cubic p(t) with p(0) = f0, p'(0) = g0, p(a) = fa, p'(a) = ga.
double MinimiseHermiteCubic(double f0, double g0, double a, double fa, double ga, double lo, double hi) {
  const double d = (ga - g0 - 2.0 * (fa - f0 - g0 * a) / a) / (a * a);
  const double c = (fa - f0 - g0 * a - d * a * a * a) / (a * a);
  auto p = [&](double t) { return f0 + t * (g0 + t * (c + t * d)); };
  double best = lo;
  auto consider = [&](double t) {
    if (t >= lo && t <= hi && p(t) < p(best)) best = t;
  };
  consider(hi);
  // p'(t) = g0 + 2 c t + 3 d t^2.
  if (std::abs(d) > 1e-300) {
    const double disc = 4.0 * c * c - 12.0 * d * g0;
    if (disc >= 0.0) {
      consider((-2.0 * c + std::sqrt(disc)) / (6.0 * d));
      consider((-2.0 * c - std::sqrt(disc)) / (6.0 * d));
    }
  } else if (std::abs(c) > 1e-300) {
    consider(-g0 / (2.0 * c));
  }
  return best;
}

// Armijo backtracking along the projected path clamp(x + alpha delta) from alpha = 1, as Ceres'
// projected line search: `trial` holds the accepted point (alpha = 1 unless the cost there fails
// the sufficient decrease); each contraction is the minimiser of the cubic through the cost and
// slope at 0 and at the last alpha, kept within [kMaxContraction, kMinContraction] of it, or half
// the step when the cost there was not finite. When no alpha passes, the full step (Ceres keeps
// delta when its search fails).
void ArmijoStep(const FitProblem& problem, const Linearisation& at, const FitVector& delta, Linearisation* trial) {
  const double slope = at.gradient.dot(delta);
  const double step_norm = delta.lpNorm<Eigen::Infinity>();
  double alpha = 1.0;
  for (int evaluation = 1;; ++evaluation) {
    const bool finite = trial->Evaluate(problem, Clamp(problem, at.x + alpha * delta));
    if (finite && trial->cost <= at.cost + kSufficientDecrease * slope * alpha) return;
    const double lo = kMaxContraction * alpha, hi = kMinContraction * alpha;
    const double next = finite ? MinimiseHermiteCubic(at.cost, slope, alpha, trial->cost,
                                                      trial->gradient.dot(delta), lo, hi)
                               : std::clamp(0.5 * alpha, lo, hi);
    if (evaluation >= kMaxLineSearchEvaluations || next * step_norm < kMinStepSize) break;
    alpha = next;
  }
  if (alpha != 1.0) trial->Evaluate(problem, Clamp(problem, at.x + delta));
}

// The scaled step y of a y = rhs, delta = S y. With FitProblem::hold_bounds, a variable at a bound
// whose step component points out of the box is held there: its row and column are taken out of a
// and the step solved again (once; a newly blocked variable is left to the projection). Without
// it, the slope g . delta of the line search counts a descent the projection cannot make: at an
// exponent or a size on its bound every trial point failed the sufficient decrease and the search
// spent its 11-20 evaluations per iteration (fit_generators_bench robust=1, endon bbox40).
FitVector HeldBoundStep(const FitProblem& problem, const FitVector& x, const FitVector& scale, Matrix11 a,
                        const FitVector& rhs) {
  auto solve = [&](const Matrix11& m, const FitVector& b) {
    const Eigen::LLT<Matrix11> llt(m);
    return llt.info() == Eigen::Success ? FitVector(scale.cwiseProduct(llt.solve(b)))
                                        : FitVector::Constant(std::numeric_limits<double>::quiet_NaN());
  };
  const FitVector delta = solve(a, rhs);
  if (!problem.hold_bounds || !delta.allFinite()) return delta;
  bool held = false;
  FitVector b = rhs;
  for (int i = 0; i < kFitParameterCount; ++i) {
    if (!((x[i] <= problem.lower[i] && delta[i] < 0.0) || (x[i] >= problem.upper[i] && delta[i] > 0.0))) continue;
    const double diagonal = a(i, i);
    a.row(i).setZero();
    a.col(i).setZero();
    a(i, i) = diagonal;
    b[i] = 0.0;
    held = true;
  }
  return held ? solve(a, b) : delta;
}

}  // namespace

SolveOutcome SolveWithLevenbergMarquardt(const FitProblem& problem) {
  SolveOutcome out;
  out.x = Clamp(problem, problem.start);
  Linearisation at, trial;
  if (!at.Evaluate(problem, out.x)) {
    out.status = "FAILURE";
    out.cost = EvaluateFit(problem, out.x, nullptr, nullptr);
    return out;
  }
  at.FormNormalMatrix();
  const double function_tolerance = problem.tolerance;
  const double gradient_tolerance = problem.tolerance * 1e-2;
  const double parameter_tolerance = problem.tolerance;
  // Jacobi scaling 1 / (1 + |column|), fixed at the start.
  const FitVector scale = (FitVector::Ones().array() + at.jtj.diagonal().array().sqrt()).inverse().matrix();
  double radius = kInitialRadius, decrease_factor = 2.0;
  int invalid_steps = 0;
  auto gradient_converged = [&](const Linearisation& l) {
    return (Clamp(problem, l.x - l.gradient) - l.x).lpNorm<Eigen::Infinity>() <= gradient_tolerance;
  };
  auto reject = [&] {
    radius /= decrease_factor;
    decrease_factor *= 2.0;
  };
  out.status = "NO_CONVERGENCE";
  bool converged = gradient_converged(at);
  while (!converged && out.iterations < problem.max_iterations) {
    ++out.iterations;
    // (S A S + diag(S A S) / radius) y = -S g in the scaled variables, the step delta = S y.
    Matrix11 a = scale.asDiagonal() * at.jtj * scale.asDiagonal();
    const FitVector damping = a.diagonal().cwiseMax(kMinDiagonal).cwiseMin(kMaxDiagonal) / radius;
    a.diagonal() += damping;
    const FitVector delta = HeldBoundStep(problem, at.x, scale, a, -scale.cwiseProduct(at.gradient));
    // The model's decrease -(g . delta + delta^T A delta / 2), A = J^T J.
    const double model_change = -(at.gradient.dot(delta) + 0.5 * delta.dot(at.jtj * delta));
    if (!(delta.allFinite() && model_change > 0.0)) {
      if (++invalid_steps >= kMaxConsecutiveInvalidSteps) {
        out.status = "FAILURE";
        break;
      }
      reject();
      continue;
    }
    invalid_steps = 0;
    ArmijoStep(problem, at, delta, &trial);
    const bool finite = trial.valid;
    if ((trial.x - at.x).norm() <= parameter_tolerance * (at.x.norm() + parameter_tolerance)) {
      converged = true;
      --out.iterations;
      break;
    }
    const double change = finite ? at.cost - trial.cost : -std::numeric_limits<double>::infinity();
    if (finite && std::abs(change) <= function_tolerance * std::abs(at.cost)) {
      converged = true;
      --out.iterations;
      break;
    }
    const double relative_decrease = change / model_change;
    if (relative_decrease > kMinRelativeDecrease) {
      std::swap(at, trial);
      at.FormNormalMatrix();
      radius = std::min(kMaxRadius, radius / std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * relative_decrease - 1.0, 3)));
      decrease_factor = 2.0;
      converged = gradient_converged(at);
    } else {
      reject();
      if (radius < kMinRadius) converged = true;
    }
  }
  if (converged) out.status = "CONVERGENCE";
  out.converged = converged;
  out.usable = out.status != "FAILURE" && at.x.allFinite();
  out.x = out.usable ? at.x : Clamp(problem, problem.start);
  out.cost = out.usable ? 2.0 * at.cost : EvaluateFit(problem, out.x, nullptr, nullptr);
  return out;
}

}  // namespace sq::internal
