#include "sq/fit/fit_support.h"

#include <cmath>

namespace sq {
namespace {

// |t|^k with 0^k = 0 for k > 0 and 0^0 = 1 (the exponents here are >= 1 or their derivatives).
double AbsPow(double t, double k) { return std::pow(std::abs(t), k); }

}  // namespace

double SupportFunction(const Vector3d& a, const Eigen::Vector2d& e, const Vector3d& u) {
  return SupportFunctionGradient(a, e, u).value;
}

// With t_i = |a_i u_i|, alpha = 2/(2-e2), beta = 2/(2-e1): A = t1^alpha + t2^alpha,
// B = A^(beta/alpha), C = t3^beta, S = B + C, h = S^(1/beta). Then
//   dh/dt1 = (h/S) A^(beta/alpha - 1) t1^(alpha-1)   (t2 alike),   dh/dt3 = (h/S) t3^(beta-1),
//   dh/dalpha = (h/(beta S)) B (-(beta/alpha^2) ln A + (beta/alpha) (sum t_i^alpha ln t_i) / A),
//   dh/dbeta  = h (-ln S / beta^2 + (B ln A / alpha + C ln t3) / (beta S)),
// and dalpha/de2 = alpha^2 / 2, dbeta/de1 = beta^2 / 2.
SupportGradient SupportFunctionGradient(const Vector3d& a, const Eigen::Vector2d& e, const Vector3d& u) {
  SupportGradient g;
  const double alpha = 2.0 / (2.0 - e[1]), beta = 2.0 / (2.0 - e[0]);
  const Vector3d t = a.cwiseProduct(u).cwiseAbs();
  const double t1a = AbsPow(t[0], alpha), t2a = AbsPow(t[1], alpha);
  const double A = t1a + t2a;
  const double B = A > 0.0 ? std::pow(A, beta / alpha) : 0.0;
  const double C = AbsPow(t[2], beta);
  const double S = B + C;
  if (!(S > 0.0)) return g;  // u = 0
  const double h = std::pow(S, 1.0 / beta);
  g.value = h;
  Vector3d dh_dt = Vector3d::Zero();
  if (A > 0.0) {
    const double f = (h / S) * std::pow(A, beta / alpha - 1.0);
    dh_dt[0] = f * AbsPow(t[0], alpha - 1.0);
    dh_dt[1] = f * AbsPow(t[1], alpha - 1.0);
  }
  dh_dt[2] = (h / S) * AbsPow(t[2], beta - 1.0);
  for (int i = 0; i < 3; ++i) {
    g.d_size[i] = dh_dt[i] * std::abs(u[i]);
    g.d_direction[i] = dh_dt[i] * a[i] * (u[i] < 0.0 ? -1.0 : 1.0);
  }
  double d_alpha = 0.0, ln_a = 0.0;
  if (A > 0.0) {
    ln_a = std::log(A);
    double sum_ln = 0.0;
    if (t[0] > 0.0) sum_ln += t1a * std::log(t[0]);
    if (t[1] > 0.0) sum_ln += t2a * std::log(t[1]);
    d_alpha = (h / (beta * S)) * B * (-(beta / (alpha * alpha)) * ln_a + (beta / alpha) * sum_ln / A);
  }
  const double c_ln = t[2] > 0.0 ? C * std::log(t[2]) : 0.0;
  const double d_beta = h * (-std::log(S) / (beta * beta) + (B * ln_a / alpha + c_ln) / (beta * S));
  g.d_epsilon[0] = d_beta * beta * beta / 2.0;
  g.d_epsilon[1] = d_alpha * alpha * alpha / 2.0;
  return g;
}

double LowestPointHeight(const Superquadric& s, const Plane& plane) {
  return plane.SignedDistance(s.center) - SupportFunction(s.size, s.epsilon, s.rotation.transpose() * plane.normal);
}

// g(x) = n . c - h(a, e, R(w)^T n) + d. With R(w + dw) = R(w) Exp(J_r(w) dw),
// R^T n changes by -(J_r dw) x u = [u]x J_r dw, so dg/dw = -(dh/du)^T [u]x J_r.
double LowestPointHeight(const FitVector& x, const Plane& plane, FitJacobianRow* gradient) {
  const FitFrame frame(x);
  const Vector3d u = frame.rotation.transpose() * plane.normal;
  const SupportGradient h = SupportFunctionGradient(frame.size, frame.epsilon, u);
  const double g = plane.SignedDistance(frame.center) - h.value;
  if (gradient != nullptr) {
    gradient->setZero();
    gradient->segment<3>(kFitSize) = -h.d_size.transpose();
    gradient->segment<2>(kFitEpsilon) = -h.d_epsilon.transpose();
    gradient->segment<3>(kFitCenter) = plane.normal.transpose();
    gradient->segment<3>(kFitRotation) = -h.d_direction.transpose() * Skew(u) * frame.right_jacobian;
  }
  return g;
}

}  // namespace sq
