#include "sq/fit/fit_cost.h"

#include <algorithm>
#include <cmath>

namespace sq {

Superquadric SuperquadricFromFitVector(const FitVector& x) {
  Superquadric s;
  s.size = x.segment<3>(kFitSize);
  s.epsilon = x.segment<2>(kFitEpsilon);
  s.center = x.segment<3>(kFitCenter);
  s.rotation = RotationFromRotationVector(x.segment<3>(kFitRotation));
  return s;
}

Matrix3d SO3RightJacobian(const Vector3d& w) {
  // J_r(w) = I - (1 - cos t) / t^2 [w]x + (t - sin t) / t^3 [w]x^2, t = |w| (series below 1e-4).
  const double t2 = w.squaredNorm();
  const Matrix3d k = Skew(w);
  double a, b;
  if (t2 < 1e-8) {
    a = 0.5 - t2 / 24.0;
    b = 1.0 / 6.0 - t2 / 120.0;
  } else {
    const double t = std::sqrt(t2);
    a = (1.0 - std::cos(t)) / t2;
    b = (t - std::sin(t)) / (t2 * t);
  }
  return Matrix3d::Identity() - a * k + b * k * k;
}

FitFrame::FitFrame(const FitVector& x)
    : x(x),
      size(x.segment<3>(kFitSize)),
      epsilon(x.segment<2>(kFitEpsilon)),
      center(x.segment<3>(kFitCenter)),
      rotation(RotationFromRotationVector(x.segment<3>(kFitRotation))),
      right_jacobian(SO3RightJacobian(x.segment<3>(kFitRotation))),
      sqrt_volume(std::sqrt(size.prod())) {}

namespace {

// The same values as InsideOutsideWithDerivatives (sq/core/superquadric.h), written with one log and
// one exp per power instead of std::pow calls: the fit evaluates it for every point at every
// iteration, and std::pow was a third of the whole fit time (perf). Tests compare the two.
InsideOutsideDerivatives FastInsideOutsideWithDerivatives(const Vector3d& a, const Eigen::Vector2d& e,
                                                          const Vector3d& p) {
  const double e1 = e[0], e2 = e[1];
  const double px = 2.0 / e2, pz = 2.0 / e1;
  // |p_k / a_k| = exp(l_k); a zero coordinate contributes nothing (its power term is 0).
  double l[3], pw[3], over[3];  // ln|s|, |s|^power, |s|^power / p_k (sign of p_k)
  for (int k = 0; k < 3; ++k) {
    const double s = std::abs(p[k]) / a[k];
    if (s > 0.0) {
      l[k] = std::log(s);
      pw[k] = std::exp((k == 2 ? pz : px) * l[k]);
      over[k] = pw[k] / p[k];
    } else {
      l[k] = pw[k] = over[k] = 0.0;
    }
  }
  const double g = pw[0] + pw[1];
  const double q = e2 / e1;
  const double log_g = g > 0.0 ? std::log(g) : 0.0;
  const double gq = g > 0.0 ? std::exp(q * log_g) : 0.0;
  const double gq_over_g = g > 0.0 ? gq / g : 0.0;
  InsideOutsideDerivatives d;
  d.value = gq + pw[2];
  d.d_point.x() = pz * gq_over_g * over[0];
  d.d_point.y() = pz * gq_over_g * over[1];
  d.d_point.z() = pz * over[2];
  d.d_size.x() = -pz * gq_over_g * pw[0] / a.x();
  d.d_size.y() = -pz * gq_over_g * pw[1] / a.y();
  d.d_size.z() = -pz * pw[2] / a.z();
  d.d_epsilon[0] = -(e2 / (e1 * e1)) * gq * log_g - (2.0 / (e1 * e1)) * pw[2] * l[2];
  d.d_epsilon[1] = gq * log_g / e1 - (2.0 / (e1 * e2)) * gq_over_g * (pw[0] * l[0] + pw[1] * l[1]);
  return d;
}

}  // namespace

double FitResidual(FitCost cost, const FitVector& x, const Vector3d& q, FitJacobianRow* jacobian) {
  return FitResidual(cost, FitFrame(x), q, jacobian);
}

double FitResidual(FitCost cost, const FitFrame& frame, const Vector3d& q, FitJacobianRow* jacobian) {
  const Vector3d& a = frame.size;
  const Eigen::Vector2d& e = frame.epsilon;
  const Matrix3d& rotation = frame.rotation;
  const Vector3d p = rotation.transpose() * (q - frame.center);

  const InsideOutsideDerivatives d = FastInsideOutsideWithDerivatives(a, e, p);
  // F = 0 only at the centre; keep the powers below finite there.
  const double f = std::max(d.value, 1e-300);

  // r = g(F, a, e1, p); collect dr/dF and the direct partials, then chain through F.
  double r = 0.0, dr_df = 0.0;
  Vector3d dr_da_direct = Vector3d::Zero();
  double dr_de1_direct = 0.0;
  Vector3d dr_dp_direct = Vector3d::Zero();
  switch (cost) {
    case FitCost::kEq2: {
      // r = sqrt(V) (F - 1), V = a1 a2 a3; d sqrt(V) / da_k = sqrt(V) / (2 a_k).
      const double sv = frame.sqrt_volume;
      r = sv * (d.value - 1.0);
      dr_df = sv;
      dr_da_direct = (0.5 * r) * a.cwiseInverse();
      break;
    }
    case FitCost::kFe1: {
      // r = sqrt(V) (F^e1 - 1); d F^e1 = e1 F^(e1-1) dF, d F^e1 / de1 = F^e1 ln F.
      const double sv = frame.sqrt_volume;
      const double log_f = std::log(f);
      const double fe = std::exp(e[0] * log_f);
      r = sv * (fe - 1.0);
      dr_df = sv * e[0] * fe / f;
      dr_da_direct = (0.5 * r) * a.cwiseInverse();
      dr_de1_direct = sv * fe * log_f;
      break;
    }
    case FitCost::kEuclidean:  // the radial residual; the caller applies the frozen per-point factor
    case FitCost::kRadial: {
      // r = |p| (1 - G), G = F^(-e1/2): dG = -(e1/2) G / F dF, dG/de1 = -G ln F / 2.
      const double norm = p.norm();
      const double log_f = std::log(f);
      const double g = std::exp(-0.5 * e[0] * log_f);
      r = norm * (1.0 - g);
      dr_df = norm * 0.5 * e[0] * g / f;
      dr_de1_direct = norm * 0.5 * g * log_f;
      if (norm > 0.0) dr_dp_direct = (1.0 - g) * p / norm;
      break;
    }
  }
  if (jacobian != nullptr) {
    FitJacobianRow& j = *jacobian;
    j.segment<3>(kFitSize) = (dr_df * d.d_size + dr_da_direct).transpose();
    j(kFitEpsilon) = dr_df * d.d_epsilon[0] + dr_de1_direct;
    j(kFitEpsilon + 1) = dr_df * d.d_epsilon[1];
    const Vector3d dr_dp = dr_df * d.d_point + dr_dp_direct;
    // dp/dt = -R^T; dp/dw = [p]x J_r(w), and g^T [p]x = (g x p)^T (no 3 x 3 product per point).
    j.segment<3>(kFitCenter) = -(rotation * dr_dp).transpose();
    j.segment<3>(kFitRotation) = dr_dp.cross(p).transpose() * frame.right_jacobian;
    if (!j.allFinite()) j.setZero();  // a point at the very centre: no usable direction
  }
  return std::isfinite(r) ? r : 0.0;
}

namespace {

// rho(s) and rho'(s) for s = r^2.
void Loss(FitLoss loss, double c, double s, double* rho, double* rho_prime) {
  switch (loss) {
    case FitLoss::kNone:
      *rho = s;
      *rho_prime = 1.0;
      return;
    case FitLoss::kCauchy: {
      const double c2 = c * c;
      *rho = c2 * std::log1p(s / c2);
      *rho_prime = 1.0 / (1.0 + s / c2);
      return;
    }
    case FitLoss::kHuber: {
      if (s <= c * c) {
        *rho = s;
        *rho_prime = 1.0;
      } else {
        const double root = std::sqrt(s);
        *rho = 2.0 * c * root - c * c;
        *rho_prime = c / root;
      }
      return;
    }
  }
}

}  // namespace

double RobustLoss(FitLoss loss, double scale, double residual) {
  double rho = 0.0, rho_prime = 1.0;
  Loss(loss, scale, residual * residual, &rho, &rho_prime);
  return rho;
}

void RobustifyResidual(FitLoss loss, double scale, double* residual, FitJacobianRow* jacobian) {
  if (loss == FitLoss::kNone) return;
  const double r = *residual;
  double rho = 0.0, rho_prime = 1.0;
  Loss(loss, scale, r * r, &rho, &rho_prime);
  const double root = std::sqrt(rho);
  // r~ = sign(r) sqrt(rho(r^2)); dr~/dr = rho'(r^2) |r| / sqrt(rho(r^2)), which tends to 1 at r = 0.
  const double factor = root > 1e-150 ? rho_prime * std::abs(r) / root : 1.0;
  *residual = std::copysign(root, r);
  if (jacobian != nullptr) *jacobian *= factor;
}

}  // namespace sq
