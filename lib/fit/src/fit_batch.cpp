// The fe1 residuals of FitResidual (fit_cost.cpp) for kFitBatch points at once: the same formulas
// on Eigen arrays, whose log and exp are vectorised, where the one-point form calls the scalar
// ones ten times per point (with the loss's log1p, a fifth of a fit's time, perf).
// Tests compare the two (tests/fit_cost_test.cpp).
#include <algorithm>
#include <cmath>

#include "fit_problem.h"

namespace sq::internal {
namespace {

using BatchArray = Eigen::Array<double, kFitBatch, 1>;

// x where `positive`, else 0.
BatchArray BatchWhere(const Eigen::Array<bool, kFitBatch, 1>& positive, const BatchArray& x) { return positive.select(x, 0.0); }

// log(base), base^exponent and base^exponent / divisor; with kMasked each is 0 where base is not
// positive (BatchWhere). Not masked when every base is positive: Eigen 3.4's select is not
// vectorised, and the values there are the same.
template <bool kMasked>
inline void BatchPower(const BatchArray& base, double exponent, const BatchArray& divisor, BatchArray* log,
                       BatchArray* power, BatchArray* quotient) {
  if constexpr (kMasked) {
    const Eigen::Array<bool, kFitBatch, 1> positive = base > 0.0;
    *log = BatchWhere(positive, base.log());
    const BatchArray unmasked = (exponent * *log).exp();
    *power = BatchWhere(positive, unmasked);
    *quotient = BatchWhere(positive, unmasked / divisor);
  } else {
    *log = base.log();
    *power = (exponent * *log).exp();
    *quotient = *power / divisor;
  }
}

// BatchPower masked when some base is not positive.
inline void BatchPower(bool all_positive, const BatchArray& base, double exponent, const BatchArray& divisor,
                       BatchArray* log, BatchArray* power, BatchArray* quotient) {
  if (all_positive) BatchPower<false>(base, exponent, divisor, log, power, quotient);
  else BatchPower<true>(base, exponent, divisor, log, power, quotient);
}

}  // namespace

void Fe1ResidualBatch(const FitFrame& frame, const Vector3d* q, int count, double* residuals,
                      FitBatchJacobian* jacobian) {
  const Matrix3d& rotation = frame.rotation;
  const Vector3d& a = frame.size;
  BatchArray p[3];
  for (int i = 0; i < kFitBatch; ++i) {
    // Rows past `count` repeat the last point (their results are not used).
    const Vector3d v = rotation.transpose() * (q[std::min(i, count - 1)] - frame.center);
    for (int k = 0; k < 3; ++k) p[k][i] = v[k];
  }
  const double e1 = frame.epsilon[0], e2 = frame.epsilon[1];
  const double px = 2.0 / e2, pz = 2.0 / e1;
  // The inside-outside function F and its derivatives (FastInsideOutsideWithDerivatives); a zero
  // coordinate contributes nothing.
  BatchArray s[3], l[3], pw[3], over[3];
  bool positive = true;
  for (int k = 0; k < 3; ++k) {
    s[k] = p[k].abs() / a[k];
    positive = positive && (s[k] > 0.0).all();
  }
  for (int k = 0; k < 3; ++k) BatchPower(positive, s[k], k == 2 ? pz : px, p[k], &l[k], &pw[k], &over[k]);
  const BatchArray g = pw[0] + pw[1];
  BatchArray log_g, gq, gq_over_g;
  BatchPower((g > 0.0).all(), g, e2 / e1, g, &log_g, &gq, &gq_over_g);
  const BatchArray value = gq + pw[2];
  // r = sqrt(V) (F^e1 - 1).
  const double sv = frame.sqrt_volume;
  const BatchArray f = value.max(1e-300);
  const BatchArray log_f = f.log();
  const BatchArray fe = (e1 * log_f).exp();
  const BatchArray r = sv * (fe - 1.0);
  for (int i = 0; i < count; ++i) residuals[i] = std::isfinite(r[i]) ? r[i] : 0.0;
  if (jacobian == nullptr) return;
  const BatchArray dr_df = sv * e1 * fe / f;
  FitBatchJacobian& j = *jacobian;
  const BatchArray half_r = 0.5 * r;
  j.col(kFitSize) = (dr_df * (-pz * gq_over_g * pw[0] / a.x()) + half_r * (1.0 / a.x())).matrix();
  j.col(kFitSize + 1) = (dr_df * (-pz * gq_over_g * pw[1] / a.y()) + half_r * (1.0 / a.y())).matrix();
  j.col(kFitSize + 2) = (dr_df * (-pz * pw[2] / a.z()) + half_r * (1.0 / a.z())).matrix();
  const BatchArray d_e1 = -(e2 / (e1 * e1)) * gq * log_g - (2.0 / (e1 * e1)) * pw[2] * l[2];
  const BatchArray d_e2 = gq * log_g / e1 - (2.0 / (e1 * e2)) * gq_over_g * (pw[0] * l[0] + pw[1] * l[1]);
  j.col(kFitEpsilon) = (dr_df * d_e1 + sv * fe * log_f).matrix();
  j.col(kFitEpsilon + 1) = (dr_df * d_e2).matrix();
  const BatchArray dp[3] = {dr_df * (pz * gq_over_g * over[0]), dr_df * (pz * gq_over_g * over[1]),
                       dr_df * (pz * over[2])};
  // dp/dt = -R^T; dp/dw = [p]x J_r(w): the row (dr/dp x p)^T J_r.
  // The sums accumulated in arrays, in the same order: as one expression each packet went through
  // a call (callgrind).
  BatchArray sum;
  for (int c = 0; c < 3; ++c) {
    sum = rotation(c, 0) * dp[0];
    sum += rotation(c, 1) * dp[1];
    sum += rotation(c, 2) * dp[2];
    j.col(kFitCenter + c) = -sum.matrix();
  }
  const BatchArray cross[3] = {dp[1] * p[2] - dp[2] * p[1], dp[2] * p[0] - dp[0] * p[2], dp[0] * p[1] - dp[1] * p[0]};
  const Matrix3d& jr = frame.right_jacobian;
  for (int c = 0; c < 3; ++c) {
    sum = cross[0] * jr(0, c);
    sum += cross[1] * jr(1, c);
    sum += cross[2] * jr(2, c);
    j.col(kFitRotation + c) = sum.matrix();
  }
  // allFinite() as one vectorised sum: x - x is 0 for every finite x and NaN otherwise.
  if ((j.array() - j.array()).sum() == 0.0) return;
  for (int i = 0; i < count; ++i)
    if (!j.row(i).allFinite()) j.row(i).setZero();  // a point at the very centre: no usable direction
}

void CauchyBatch(double scale, int count, double* residuals, FitBatchJacobian* jacobian) {
  // RobustifyResidual's kCauchy on kFitBatch residuals: rho = c^2 ln(1 + s / c^2), s = r^2,
  // r~ = sign(r) sqrt(rho), dr~/dr = rho'(s) |r| / sqrt(rho). ln(1 + x) as ln(u) x / (u - 1),
  // u = 1 + x (exact where u rounds to 1), so that it vectorises as log does.
  const double c2 = scale * scale;
  BatchArray r = BatchArray::Zero();
  for (int i = 0; i < count; ++i) r[i] = residuals[i];
  const BatchArray x = r.square() / c2;
  const BatchArray u = 1.0 + x;
  const Eigen::Array<bool, kFitBatch, 1> rounds_to_one = u == 1.0;
  // The log materialised before the select: Eigen 3.4's Select is evaluated one coefficient at a
  // time, and a log inside it calls the scalar std::log (callgrind).
  const BatchArray ratio = u.log() * x / (u - 1.0);
  const BatchArray log1p = rounds_to_one.select(x, ratio);
  const BatchArray root = (c2 * log1p).sqrt();
  for (int i = 0; i < count; ++i) residuals[i] = std::copysign(root[i], r[i]);
  if (jacobian == nullptr) return;
  const BatchArray slope = r.abs() / (u * root);
  const BatchArray factor = (root > 1e-150).select(slope, 1.0);
  jacobian->array().colwise() *= factor;
}

}  // namespace sq::internal
