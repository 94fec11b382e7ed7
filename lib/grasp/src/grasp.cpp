#include "sq/grasp/grasp.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <limits>
#include <tuple>

#include <coin/IpIpoptApplication.hpp>
#include <coin/IpSolveStatistics.hpp>
#include <coin/IpTNLP.hpp>

#include "sq/core/mesh.h"
#include "sq/io/json_io.h"
#include "sq/solver/ipopt_dense_solver.h"
#include "grasp_internal.h"

namespace sq {
namespace {

using Clock = std::chrono::steady_clock;
double MsSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

// Right Jacobian of SO(3): Exp(w + d) ~ Exp(w) Exp(J_r(w) d).
Matrix3d RightJacobian(const Vector3d& w) {
  const double th = w.norm();
  const Matrix3d k = Skew(w);
  if (th < 1e-6) return Matrix3d::Identity() - 0.5 * k + k * k / 6.0;
  return Matrix3d::Identity() - (1.0 - std::cos(th)) / (th * th) * k + (th - std::sin(th)) / (th * th * th) * k * k;
}

// F at an object-frame point and its gradient with respect to the point only: the same formulas as
// InsideOutsideWithDerivatives (superquadric.h) without the size and exponent derivatives the
// grasp never uses: their logarithms and extra powers cost a third of the solver's evaluation
// time (profiled). With u = |x/a1|^(2/e2), G = u + v: dF/dx = (2/e1) G^(e2/e1 - 1) u / x.
// Checked against InsideOutsideWithDerivatives by the derivative test of the grasp problem.
double InsideOutsideAndPointGradient(const Vector3d& a, const Eigen::Vector2d& e, const Vector3d& p, Vector3d* d_point) {
  const double e1 = e[0], e2 = e[1];
  auto abs_pow = [](double t, double q) { return t == 0.0 ? 0.0 : std::pow(std::abs(t), q); };
  const double u = abs_pow(p.x() / a.x(), 2.0 / e2), v = abs_pow(p.y() / a.y(), 2.0 / e2);
  const double w = abs_pow(p.z() / a.z(), 2.0 / e1);
  const double g = u + v;
  const double gq = abs_pow(g, e2 / e1);
  if (d_point) {
    const double gq_over_g = g > 0.0 ? gq / g : 0.0;
    *d_point = (2.0 / e1) * Vector3d(p.x() == 0.0 ? 0.0 : gq_over_g * u / p.x(), p.y() == 0.0 ? 0.0 : gq_over_g * v / p.y(),
                                     p.z() == 0.0 ? 0.0 : w / p.z());
  }
  return gq + w;
}

// F (power = false) or F^e1 (power = true) of `s` at a world point, and its gradient in the world.
double Field(const Superquadric& s, const Vector3d& p_world, bool power, Vector3d* grad_world) {
  Vector3d d_point;
  double v = InsideOutsideAndPointGradient(s.size, s.epsilon, s.ObjectFromWorld(p_world), grad_world ? &d_point : nullptr);
  Vector3d g = grad_world ? Vector3d(s.rotation * d_point) : Vector3d::Zero();
  if (power) {
    const double e1 = s.epsilon[0];
    const double vp = v > 0.0 ? std::pow(v, e1) : 0.0;
    g *= v > 1e-300 ? e1 * vp / v : 0.0;
    v = vp;
  }
  if (grad_world) *grad_world = g;
  return v;
}

// Signed radial distance of a world point from the surface of `s` (method.md section 1):
// r (1 - F^(-e1/2)) with r = |p_object|, > 0 outside, < 0 inside, and its world gradient. Exact
// along the ray from the centre; a clearance in metres that does not depend on the exponents.
double RadialClearance(const Superquadric& s, const Vector3d& p_world, Vector3d* grad_world) {
  const Vector3d p = s.ObjectFromWorld(p_world);
  const double r = p.norm();
  const InsideOutsideDerivatives d = InsideOutsideWithDerivatives(s.size, s.epsilon, p);
  if (r < 1e-9 || !(d.value > 0.0)) {
    if (grad_world) *grad_world = Vector3d::Zero();
    return -s.size.minCoeff();
  }
  const double e1 = s.epsilon[0];
  const double fm = std::pow(d.value, -0.5 * e1);  // F^(-e1/2)
  if (grad_world) *grad_world = s.rotation * ((p / r) * (1.0 - fm) + r * 0.5 * e1 * fm / d.value * d.d_point);
  return r * (1.0 - fm);
}

// Height above the plane of the lowest point of the palm-side half of an ellipsoid (exponents 1, 1),
// exactly, and its derivative. The half is {c + A u : |u| = 1, u . m >= 0} with A = R_H S (S the
// semi-axes, R_H the ellipsoid's axes in the root frame, m the unit axis of the hemisphere in H's
// frame), so h = n . c + d + min over the hemisphere of v . u with v = A^T n = S R_H^T n: the
// minimum of a linear function on a hemisphere is at -v/|v| when that lies on it (v . m <= 0),
// otherwise on the rim at -v_perp/|v_perp| (v_perp = v - (v . m) m). The two branches meet with
// equal value and gradient at v . m = 0, so the height is C1 in the pose: one smooth constraint
// instead of one per sampled point, and stronger than them (it holds for the whole continuous
// half). |.| is smoothed as sqrt(|.|^2 + kTableSmoothing^2) (conservative by < 1e-6 m) because
// |v_perp| -> 0 when the rim is level. Returns the height; *dphi_dv the gradient of the subtracted
// term with respect to v.
constexpr double kTableSmoothing = 1e-6;
double HalfEllipsoidLowestTerm(const Vector3d& v, const Vector3d& m, Vector3d* dphi_dv) {
  const double vm = v.dot(m);
  const Vector3d vv = vm > 0.0 ? Vector3d(v - vm * m) : v;
  const double phi = std::sqrt(vv.squaredNorm() + kTableSmoothing * kTableSmoothing);
  if (dphi_dv) *dphi_dv = vv / phi;
  return phi;
}

// The optimisation problem of one hand, root frame. Variables x = (t, w): palm position and the
// rotation vector about the start orientation.
struct HandProblem {
  Superquadric object;
  bool power = true;
  std::vector<Vector3d> points_hand;  // h_i, hand frame
  std::optional<Plane> table;
  double table_margin_m = 0.0;
  std::vector<Vector3d> table_points_hand;  // HandDescription::table_points_hand: one row each
  // The table as one exact constraint on H's palm-side half (HalfEllipsoidLowestTerm) when H is an
  // ellipsoid (exponents 1, 1); otherwise one row per sampled point. H's semi-axes (stretched),
  // hand_from_ellipsoid and the hemisphere's axis towards the palm in H's frame.
  bool table_exact = false;
  Vector3d h_size = Vector3d::Ones();
  Matrix3d hand_from_ellipsoid = Matrix3d::Identity();
  Vector3d towards_palm_unit = -Vector3d::UnitZ();
  double palm_clearance_m = 0.0;
  std::vector<ApproachCone> cones;
  std::vector<Superquadric> obstacles;
  Vector3d ws_min, ws_max;
  // Centring term (GraspCentringOptions::weight): w / s^2 |P (c_H - c_O)|^2 with P the projector
  // perpendicular to the palm normal n = R n_hand and c_H = t + R c_hand.
  double centring_weight = 0.0;
  double centring_scale_m = 0.03;
  // Centring constraint (GraspCentringOptions::tolerance_m): |P (c_H - c_O)|^2 / s^2 <= bound, in
  // units of s^2 so that Ipopt's and our feasibility tolerances mean the same as for the other
  // rows; no row when the tolerance is 0.
  double centring_bound = 0.0;
  Vector3d c_hand = Vector3d::Zero();
  Vector3d n_hand = Vector3d::UnitZ();

  int NumConstraints() const {
    const int l = static_cast<int>(points_hand.size());
    return 1 + TableRows() + static_cast<int>(cones.size()) + (centring_bound > 0.0 ? 1 : 0) +
           static_cast<int>(obstacles.size()) * (l + 1);
  }
  int TableRows() const {
    return table ? (table_exact ? 1 : static_cast<int>(points_hand.size())) + static_cast<int>(table_points_hand.size()) : 0;
  }
  // Height of H's palm-side half above the table at (t, R), exactly (table_exact) or the min over
  // the sampled points; the gradients when both pointers are given (jr: J_r(w)).
  double TableClearance(const Vector3d& t, const Matrix3d& r) const {
    if (!table) return kInf;
    if (table_exact) {
      const Vector3d v = h_size.asDiagonal() * (hand_from_ellipsoid.transpose() * (r.transpose() * table->normal));
      return table->SignedDistance(t + r * c_hand) - HalfEllipsoidLowestTerm(v, towards_palm_unit, nullptr);
    }
    double low = kInf;
    for (const Vector3d& h : points_hand) low = std::min(low, table->SignedDistance(t + r * h));
    return low;
  }
  // Lower and upper bounds of every constraint, in the order of Evaluate.
  void Bounds(double* lo, double* hi) const {
    int k = 0;
    lo[k] = palm_clearance_m, hi[k++] = kInf;
    if (table)
      for (int i = 0; i < TableRows(); ++i) lo[k] = table_margin_m, hi[k++] = kInf;
    for (const auto& c : cones) lo[k] = std::cos(c.half_angle_rad), hi[k++] = kInf;
    if (centring_bound > 0.0) lo[k] = -kInf, hi[k++] = centring_bound;
    for (std::size_t o = 0; o < obstacles.size(); ++o)
      for (std::size_t i = 0; i <= points_hand.size(); ++i) lo[k] = 0.0, hi[k++] = kInf;
  }

  // Cost, its gradient, constraints and their (dense, row-major m x 6) Jacobian at x, and the
  // Gauss-Newton matrix of the cost (6 x 6; needs grad): 2/L sum J_i J_i^T over the points' residual
  // gradients J_i plus 2 k J_e^T J_e of the centring term. Any output pointer may be null.
  void Evaluate(const Matrix3d& r_start, const double* x, double* cost, double* grad, double* g, double* jac,
                Eigen::Matrix<double, 6, 6>* gauss_newton = nullptr) const {
    const Vector3d t(x[0], x[1], x[2]);
    const Vector3d w(x[3], x[4], x[5]);
    const Matrix3d r = r_start * RotationFromRotationVector(w);
    const Matrix3d jr = RightJacobian(w);
    // d(R h)/dw = -R [h]x J_r.
    auto d_rot = [&](const Vector3d& h) -> Eigen::Matrix3d { return -r * Skew(h) * jr; };
    const int l = static_cast<int>(points_hand.size());
    if (cost || grad) {
      double f = 0.0;
      Eigen::Matrix<double, 6, 1> df = Eigen::Matrix<double, 6, 1>::Zero();
      if (gauss_newton) gauss_newton->setZero();
      for (const Vector3d& h : points_hand) {
        Vector3d gp;
        const double res = Field(object, t + r * h, power, grad ? &gp : nullptr) - 1.0;
        f += res * res;
        if (grad) {
          Eigen::Matrix<double, 6, 1> ji;
          ji.head<3>() = gp;
          ji.tail<3>() = (gp.transpose() * d_rot(h)).transpose();
          df += 2.0 * res * ji;
          if (gauss_newton) gauss_newton->selfadjointView<Eigen::Lower>().rankUpdate(ji, 2.0 / l);
        }
      }
      f /= l;
      df /= l;
      if (centring_weight > 0.0) {
        // e = P d, d = c_H - c_O, P = I - n n^T:  de = P dd - (n d^T + (n . d) I) dn, with
        // dd/dt = I, dd/dw = -R [c_hand]x J_r and dn/dw = -R [n_hand]x J_r.
        const double k = centring_weight / (centring_scale_m * centring_scale_m);
        const Vector3d n = r * n_hand;
        const Vector3d d = t + r * c_hand - object.center;
        const Matrix3d proj = Matrix3d::Identity() - n * n.transpose();
        const Vector3d e = proj * d;
        f += k * e.squaredNorm();
        if (grad) {
          const Matrix3d de_dw = proj * d_rot(c_hand) - (n * d.transpose() + n.dot(d) * Matrix3d::Identity()) * d_rot(n_hand);
          df.head<3>() += 2.0 * k * proj * e;
          df.tail<3>() += 2.0 * k * de_dw.transpose() * e;
          if (gauss_newton) {
            Eigen::Matrix<double, 3, 6> je;
            je << proj, de_dw;
            gauss_newton->selfadjointView<Eigen::Lower>().rankUpdate(je.transpose(), 2.0 * k);
          }
        }
      }
      if (cost) *cost = f;
      if (grad)
        for (int i = 0; i < 6; ++i) grad[i] = df[i];
      if (gauss_newton) *gauss_newton = gauss_newton->selfadjointView<Eigen::Lower>();
    }
    if (!g && !jac) return;
    int k = 0;
    auto put = [&](double value, const Vector3d& d_t, const Vector3d& d_w) {
      if (g) g[k] = value;
      if (jac) {
        for (int i = 0; i < 3; ++i) jac[6 * k + i] = d_t[i], jac[6 * k + 3 + i] = d_w[i];
      }
      ++k;
    };
    {
      Vector3d gp;
      const double v = RadialClearance(object, t, &gp);  // palm outside by a clearance [m]
      put(v, gp, Vector3d::Zero());
    }
    if (table && table_exact) {
      // The lowest point of the continuous palm-side half (HalfEllipsoidLowestTerm), with
      // d(R^T n)/dw = [R^T n]x J_r.
      const Vector3d& nrm = table->normal;
      const Vector3d rt_n = r.transpose() * nrm;
      const Matrix3d st = h_size.asDiagonal() * hand_from_ellipsoid.transpose();
      Vector3d dphi_dv;
      const double phi = HalfEllipsoidLowestTerm(st * rt_n, towards_palm_unit, &dphi_dv);
      const Eigen::Matrix3d dv_dw = st * Skew(rt_n) * jr;
      put(table->SignedDistance(t + r * c_hand) - phi, nrm,
          (nrm.transpose() * d_rot(c_hand)).transpose() - dv_dw.transpose() * dphi_dv);
    } else if (table) {
      // h(p_i) = n . p_i + d >= margin for every point: smooth, and right for a tilted plane.
      for (const Vector3d& h : points_hand) {
        const Vector3d p = t + r * h;
        put(table->SignedDistance(p), table->normal, (table->normal.transpose() * d_rot(h)).transpose());
      }
    }
    if (table)
      for (const Vector3d& h : table_points_hand)
        put(table->SignedDistance(t + r * h), table->normal, (table->normal.transpose() * d_rot(h)).transpose());
    for (const auto& c : cones) {
      // (R a) . d >= cos(half angle).
      put((r * c.axis_hand).dot(c.direction_root), Vector3d::Zero(),
          (c.direction_root.transpose() * d_rot(c.axis_hand)).transpose());
    }
    if (centring_bound > 0.0) {
      // |e|^2 / s^2 with e = P d as in the centring term: gradient 2 e^T [P, de/dw] / s^2.
      const double k2 = 1.0 / (centring_scale_m * centring_scale_m);
      const Vector3d n = r * n_hand;
      const Vector3d d = t + r * c_hand - object.center;
      const Matrix3d proj = Matrix3d::Identity() - n * n.transpose();
      const Vector3d e = proj * d;
      const Matrix3d de_dw = proj * d_rot(c_hand) - (n * d.transpose() + n.dot(d) * Matrix3d::Identity()) * d_rot(n_hand);
      put(k2 * e.squaredNorm(), 2.0 * k2 * proj * e, 2.0 * k2 * de_dw.transpose() * e);
    }
    for (const auto& ob : obstacles) {
      for (int i = 0; i <= l; ++i) {
        const Vector3d h = i < l ? points_hand[i] : Vector3d::Zero();
        Vector3d gp;
        const double v = Field(ob, t + r * h, true, &gp) - 1.0;
        put(v, gp, (gp.transpose() * d_rot(h)).transpose());
      }
    }
  }
};

// Ipopt's view of one start.
class HandNlp : public Ipopt::TNLP {
 public:
  HandNlp(const HandProblem& p, const Matrix3d& r_start, const Vector3d& t_start, GraspHessian hessian)
      : p_(p), hessian_(hessian), r_start_(r_start), t_start_(t_start) {}

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = 6;
    m = p_.NumConstraints();
    nnz_jac = 6 * m;
    nnz_h = 21;  // dense lower triangle of the 6 x 6 Hessian
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index, double* xl, double* xu, Ipopt::Index, double* gl, double* gu) override {
    for (int i = 0; i < 3; ++i) {
      xl[i] = p_.ws_min[i], xu[i] = p_.ws_max[i];
      xl[3 + i] = -kPi, xu[3 + i] = kPi;
    }
    p_.Bounds(gl, gu);
    return true;
  }
  bool get_starting_point(Ipopt::Index, bool, double* x, bool, double*, double*, Ipopt::Index, bool,
                          double*) override {
    for (int i = 0; i < 3; ++i) x[i] = t_start_[i], x[3 + i] = 0.0;
    return true;
  }
  // Ipopt asks for f, grad f, g and its Jacobian at the same x in separate calls: one pass over
  // the points computes them all and serves the rest from the cache (keyed by the bytes of x).
  bool eval_f(Ipopt::Index, const double* x, bool, double& f) override {
    Update(x);
    f = f_;
    return std::isfinite(f);
  }
  bool eval_grad_f(Ipopt::Index, const double* x, bool, double* grad) override {
    Update(x);
    std::copy(grad_, grad_ + 6, grad);
    return true;
  }
  bool eval_g(Ipopt::Index, const double* x, bool, Ipopt::Index, double* g) override {
    Update(x);
    std::copy(g_.begin(), g_.end(), g);
    return true;
  }
  bool eval_jac_g(Ipopt::Index, const double* x, bool, Ipopt::Index m, Ipopt::Index, Ipopt::Index* rows,
                  Ipopt::Index* cols, double* values) override {
    if (!values) {
      for (int k = 0; k < m; ++k)
        for (int i = 0; i < 6; ++i) rows[6 * k + i] = k, cols[6 * k + i] = i;
      return true;
    }
    Update(x);
    std::copy(jac_x_.begin(), jac_x_.end(), values);
    return true;
  }
  // Hessian of the Lagrangian sigma f + sum lambda_k g_k. kFiniteDifference: forward differences
  // of its ANALYTIC gradient (6 extra evaluations of every term). kGaussNewton: the cost's
  // Gauss-Newton matrix (exact first-derivative products, positive semi-definite, no extra pass
  // over the points) plus forward differences of the constraints' analytic Jacobian only (a few
  // cheap rows; their curvature, e.g. the palm's clearance around a curved object, matters).
  // Newton-type steps converge in a fraction of the iterations a limited-memory quasi-Newton
  // needs here.
  bool eval_h(Ipopt::Index, const double* x, bool, double sigma, Ipopt::Index m, const double* lambda, bool,
              Ipopt::Index, Ipopt::Index* rows, Ipopt::Index* cols, double* values) override {
    if (!values) {
      int k = 0;
      for (int i = 0; i < 6; ++i)
        for (int j = 0; j <= i; ++j) rows[k] = i, cols[k] = j, ++k;
      return true;
    }
    const bool gauss_newton = hessian_ == GraspHessian::kGaussNewton;
    jac_.resize(6 * m);
    // Gradient of sum lambda_k g_k (+ sigma f unless Gauss-Newton) at xx.
    auto lagrangian_gradient = [&](const double* xx, double* out) {
      double gf[6] = {0, 0, 0, 0, 0, 0};
      p_.Evaluate(r_start_, xx, nullptr, gauss_newton ? nullptr : gf, nullptr, jac_.data());
      for (int i = 0; i < 6; ++i) {
        out[i] = sigma * gf[i];
        for (int k = 0; k < m; ++k) out[i] += lambda[k] * jac_[6 * k + i];
      }
    };
    double g0[6], g1[6], xx[6];
    Eigen::Matrix<double, 6, 6> hess = Eigen::Matrix<double, 6, 6>::Zero();
    Update(x);
    for (int i = 0; i < 6; ++i) {
      g0[i] = gauss_newton ? 0.0 : sigma * grad_[i];
      for (int k = 0; k < m; ++k) g0[i] += lambda[k] * jac_x_[6 * k + i];
    }
    for (int j = 0; j < 6; ++j) {
      const double h = 1e-6;
      for (int i = 0; i < 6; ++i) xx[i] = x[i];
      xx[j] += h;
      lagrangian_gradient(xx, g1);
      for (int i = 0; i < 6; ++i) hess(i, j) = (g1[i] - g0[i]) / h;
    }
    hess = 0.5 * (hess + hess.transpose()).eval();
    if (gauss_newton) hess += sigma * gn_;
    int k = 0;
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j <= i; ++j) values[k++] = hess(i, j);
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index, const double* x, const double*, const double*,
                         Ipopt::Index, const double*, const double*, double, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    status_ = status;
    for (int i = 0; i < 6; ++i) x_[i] = x[i];
  }

  Ipopt::SolverReturn status_ = Ipopt::INTERNAL_ERROR;
  double x_[6] = {0, 0, 0, 0, 0, 0};

 private:
  void Update(const double* x) {
    if (valid_ && std::equal(x, x + 6, x_cached_)) return;
    const int m = p_.NumConstraints();
    g_.resize(m);
    jac_x_.resize(6 * m);
    p_.Evaluate(r_start_, x, &f_, grad_, g_.data(), jac_x_.data(),
                hessian_ == GraspHessian::kGaussNewton ? &gn_ : nullptr);
    std::copy(x, x + 6, x_cached_);
    valid_ = true;
  }

  const HandProblem& p_;
  GraspHessian hessian_;
  std::vector<double> jac_;
  Eigen::Matrix<double, 6, 6> gn_ = Eigen::Matrix<double, 6, 6>::Zero();  // cached with f at x_cached_
  // The cache of Update: f, grad f, g and the Jacobian at x_cached_.
  bool valid_ = false;
  double x_cached_[6] = {0, 0, 0, 0, 0, 0};
  double f_ = 0.0, grad_[6] = {0, 0, 0, 0, 0, 0};
  std::vector<double> g_, jac_x_;
  Matrix3d r_start_;
  Vector3d t_start_;
};

const char* SolverReturnName(Ipopt::SolverReturn s) {
  switch (s) {
    case Ipopt::SUCCESS: return "Solve_Succeeded";
    case Ipopt::MAXITER_EXCEEDED: return "Maximum_Iterations_Exceeded";
    case Ipopt::CPUTIME_EXCEEDED: return "Maximum_CpuTime_Exceeded";
    case Ipopt::STOP_AT_TINY_STEP: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::STOP_AT_ACCEPTABLE_POINT: return "Solved_To_Acceptable_Level";
    case Ipopt::LOCAL_INFEASIBILITY: return "Infeasible_Problem_Detected";
    case Ipopt::RESTORATION_FAILURE: return "Restoration_Failed";
    case Ipopt::DIVERGING_ITERATES: return "Diverging_Iterates";
    default: return "Error";
  }
}

// The most the model's width along the hand's closing axis may be (GraspHandOptions::closing_span);
// 0: no span for this hand.
double ClosingSpan(const HandDescription& hand, const GraspOptions& o) {
  if (!o.hand.closing_span || !(hand.max_aperture_m > 0.0)) return 0.0;
  return std::max(hand.max_aperture_m - o.hand.closing_margin_m, 1e-6);
}

// The grip box's frame in the hand's: x the hand's x, z the palm normal, y = z x x.
Matrix3d HandFromPalm(const HandDescription& hand) {
  const Vector3d x = Vector3d::UnitX(), n = hand.palm_normal_hand;
  Matrix3d hand_from_palm;
  hand_from_palm << x, n.cross(x), n;
  return hand_from_palm;
}

// Whether gravity's line through the model's centre (along the table's normal) passes through the
// hand's grip box at the hand pose (r, t) (GraspHandOptions::weight_in_grip): a slab test in the
// palm frame of hand_model (x the hand's x, z the palm normal). Unset when not evaluated.
std::optional<bool> WeightInGrip(const Superquadric& object, const std::optional<Plane>& table,
                                 const HandDescription& hand, const GraspOptions& o, const Matrix3d& r, const Vector3d& t) {
  if (!o.hand.weight_in_grip || !table || !hand.has_grip) return std::nullopt;
  const Matrix3d palm_from_root = (r * HandFromPalm(hand)).transpose();
  const Vector3d c = palm_from_root * (object.center - t), g = palm_from_root * table->normal;
  double s_lo = -kInf, s_hi = kInf;
  for (int i = 0; i < 3; ++i) {
    const double lo = hand.grip_min_palm[i], hi = hand.grip_max_palm[i];
    if (std::abs(g[i]) < 1e-12) {
      if (c[i] < lo || c[i] > hi) return false;
      continue;
    }
    const double a = (lo - c[i]) / g[i], b = (hi - c[i]) / g[i];
    s_lo = std::max(s_lo, std::min(a, b));
    s_hi = std::min(s_hi, std::max(a, b));
  }
  return s_lo <= s_hi;
}

// Points on the model's surface for ClosingWidth: a grid of n x n cell centres on each face of its
// box, projected radially onto the surface (as MeshSuperquadric's vertices), world frame.
std::vector<Vector3d> SurfaceGrid(const Superquadric& object, int n) {
  std::vector<Vector3d> out;
  out.reserve(6 * n * n);
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign : {-1, 1}) {
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          Vector3d u;
          u[axis] = sign;
          u[(axis + 1) % 3] = -1.0 + (2.0 * i + 1.0) / n;
          u[(axis + 2) % 3] = -1.0 + (2.0 * j + 1.0) / n;
          out.push_back(object.WorldFromObject(RadialSurfacePoint(object.size, object.epsilon, u.cwiseProduct(object.size))));
        }
      }
    }
  }
  return out;
}

// The model's width along the hand's closing axis at the hand pose (r, t): with a grip box
// (HandDescription::grip_min_palm), the extent along x of the surface points (SurfaceGrid) that lie
// within the box's span across the palm and along the normal, where the digits close (inf when none
// does); without one, or without points, the whole model's (SuperquadricWidth).
double ClosingWidth(const Superquadric& object, const std::vector<Vector3d>& surface, const HandDescription& hand,
                    const Matrix3d& r, const Vector3d& t) {
  if (!hand.has_grip || surface.empty()) return SuperquadricWidth(object, r * hand.closing_axis_hand);
  const Matrix3d hand_from_palm = HandFromPalm(hand);
  const Matrix3d palm_from_root = (r * hand_from_palm).transpose();
  const Vector3d axis = hand_from_palm.transpose() * hand.closing_axis_hand;
  double lo = kInf, hi = -kInf;
  for (const Vector3d& p : surface) {
    const Vector3d q = palm_from_root * (p - t);
    if (q.y() < hand.grip_min_palm.y() || q.y() > hand.grip_max_palm.y() || q.z() < hand.grip_min_palm.z() ||
        q.z() > hand.grip_max_palm.z())
      continue;
    lo = std::min(lo, axis.dot(q));
    hi = std::max(hi, axis.dot(q));
  }
  return hi >= lo ? hi - lo : kInf;
}

// The one preference order of grasps, for the starts of a hand (SolveHand) and for `best` among
// the hands (ComputeGrasps): each flag true is preferred, in the order of Order(), then the lower cost.
struct GraspPreference {
  bool feasible = false;
  double violation = kInf;   // the largest constraint or bound violation; 0 once feasible
  bool reachable = false;    // the arm's IK reached it (true when reachability is not checked)
  bool view_aligned = true;  // the view cone applied (true without a viewpoint)
  bool closes = true;        // within the closing span (ClosingSpan)
  bool clear = true;         // the open hand clear of the model and the table at the pregrasp
  bool weighs = true;        // the weight within the grip (true when not evaluated)
  bool fits = true;          // within the aperture
  bool sweeps = true;        // no digit's sweep meets the table before closing_table_fraction
  double cost = kInf;

  // Every preference but the view cone and the cost: the stop rule of the starts
  // (GraspStartOptions::stop_after_reachable).
  bool AllMet() const { return feasible && reachable && closes && clear && weighs && fits && sweeps; }
  // The order, lexicographic, smaller first (false before true).
  auto Order() const {
    return std::make_tuple(!feasible, violation, !reachable, !view_aligned, !closes, !clear, !weighs, !fits, !sweeps, cost);
  }
  bool operator<(const GraspPreference& b) const { return Order() < b.Order(); }
};

// Whether the arm's IK reached the pose (true when reachability is not checked).
bool Reached(const std::optional<IkResult>& reach, const GraspOptions& o) {
  return (reach && reach->reachable) || !o.reachability.check;
}

// The preference of a solved pose: its constraint violation, reachability, view alignment, cost and
// measures against the options (span_m: ClosingSpan).
GraspPreference PreferenceOf(double violation, bool reachable, bool view_aligned, double cost, const GraspMeasures& m,
                             const GraspOptions& o, double span_m) {
  GraspPreference p;
  p.feasible = violation <= o.solver.feasibility_tolerance;
  p.violation = p.feasible ? 0.0 : violation;
  p.reachable = reachable;
  p.view_aligned = view_aligned;
  p.closes = span_m <= 0.0 || m.closing_width_m <= span_m;
  p.clear = o.hand.pregrasp_clearance_m < 0.0 || m.pregrasp_clearance_m >= o.hand.pregrasp_clearance_m;
  p.weighs = m.weight_in_grip.value_or(true);
  p.fits = o.hand.aperture_m <= 0.0 || m.width_m <= o.hand.aperture_m;
  p.sweeps = m.closing_table_fraction >= o.hand.closing_table_fraction;
  p.cost = cost;
  return p;
}

// The open hand's points in the hand frame (GraspHandOptions::pregrasp_clearance_m): every 1 cm
// from (0, y, z) out to each table point (x, y, z), the point itself included.
std::vector<Vector3d> OpenHandPoints(const HandDescription& hand) {
  std::vector<Vector3d> out;
  for (const Vector3d& tip : hand.table_points_hand) {
    const int n = std::max(1, static_cast<int>(std::ceil(std::abs(tip.x()) / 0.01)));
    for (int k = 0; k <= n; ++k) out.push_back(Vector3d(tip.x() * k / n, tip.y(), tip.z()));
  }
  return out;
}

// The least clearance of the open hand's points at the pregrasp of the hand pose (r, t): radial from
// `object`, and height above the table when there is one; inf without points.
double PregraspClearance(const Superquadric& object, const std::optional<Plane>& table, const HandDescription& hand,
                         const std::vector<Vector3d>& points, const Matrix3d& r, const Vector3d& t) {
  const Vector3d pre = t + r * hand.pregrasp_offset_hand;
  double low = kInf;
  for (const Vector3d& q : points) {
    low = std::min(low, RadialClearance(object, pre + r * q, nullptr));
    if (table) low = std::min(low, table->SignedDistance(pre + r * q));
  }
  return low;
}

// ClosingTableFraction (grasp.h) at the hand pose (r, t).
double DigitsMeetTableAt(const Superquadric& object, const std::optional<Plane>& table, const HandDescription& hand,
                         const Matrix3d& r, const Vector3d& t) {
  if (!table || !hand.model) return 1.0;
  const HandModel& m = *hand.model;
  const Matrix3d root_from_palm = r * m.hand_from_palm;
  constexpr int kSteps = 20;
  std::vector<bool> stopped(m.digits.size(), false);
  for (int k = 0; k <= kSteps; ++k) {
    const double s = double(k) / kSteps;
    for (std::size_t i = 0; i < m.digits.size(); ++i) {
      const DigitModel& d = m.digits[i];
      if (d.slide || stopped[i]) continue;
      // The digit's chain (grasp_trial.cpp, AppendHingeDigit): every joint about direction x z.
      const Eigen::AngleAxisd joint(d.open + s * (d.closed - d.open), d.direction.cross(Vector3d::UnitZ()).normalized());
      Matrix3d turn = Matrix3d::Identity();
      Vector3d from = d.base;
      bool on_model = false, on_table = false;
      for (double length : d.phalanges_m) {
        turn = turn * joint.toRotationMatrix();
        const Vector3d to = from + turn * d.direction * length;
        for (int q = 0; q <= 4; ++q) {
          const Vector3d p = t + root_from_palm * (from + (to - from) * (q / 4.0));
          on_model = on_model || RadialClearance(object, p, nullptr) < d.radius_m;
          on_table = on_table || table->SignedDistance(p) < d.radius_m;
        }
        from = to;
      }
      if (on_model) stopped[i] = true;
      else if (on_table) return s;
    }
  }
  return 1.0;
}

// Palm start: outside the object along -n from its centre (n the palm normal in the root frame),
// just beyond the surface, then clipped into the workspace.
Vector3d StartPosition(const HandDescription& hand, const Superquadric& object, const Matrix3d& r) {
  const Vector3d n_root = r * hand.palm_normal_hand;
  const Vector3d dir_obj = object.rotation.transpose() * (-n_root);
  const Vector3d surface = object.WorldFromObject(RadialSurfacePoint(object.size, object.epsilon, dir_obj));
  const Vector3d t = surface - 0.005 * n_root;
  return t.cwiseMax(hand.workspace_min_root).cwiseMin(hand.workspace_max_root);
}

// Start orientations: H's stretch axis along one of the object's axes (either sign), the palm
// normal along another, ranked first by whether the object's width along the hand's closing axis
// fits the closing span (span_m > 0), then whether its width along the palm normal (twice that
// semi-axis) fits the aperture (aperture_m > 0), each only with the start near every cone, then by
// the smallest cone slack (the start nearest to violating a cone comes last). Between the span and
// the aperture: whether `weight_in_grip` holds at the start's pose (its orientation, the palm at
// StartPosition), as in GraspPreference. closing_width and weight_in_grip are read at the hand pose
// (r, t), t the start's StartPosition, returned with it.
struct Start {
  Matrix3d r;
  Vector3d t;
};
std::vector<Start> StartOrientations(const HandDescription& hand, const std::vector<ApproachCone>& cones,
                                     const Superquadric& object, int count, double aperture_m, double span_m,
                                     const std::function<double(const Matrix3d&, const Vector3d&)>& closing_width,
                                     const std::function<bool(const Matrix3d&, const Vector3d&)>& weight_in_grip) {
  struct Scored {
    Matrix3d r;
    Vector3d t;
    double score;
    bool fits;
    bool closes;
    bool weighs;
  };
  std::vector<Scored> all;
  auto score = [&](const Matrix3d& r) {
    double s = kInf;
    for (const auto& c : cones) s = std::min(s, (r * c.axis_hand).dot(c.direction_root) - std::cos(c.half_angle_rad));
    return cones.empty() ? 0.0 : s;
  };
  // Hand-frame axes: the stretch axis and the palm normal.
  const Matrix3d e = hand.hand_from_ellipsoid;
  const Vector3d y_hand = e.col(hand.stretch_axis >= 0 ? hand.stretch_axis : 1);
  const Vector3d n_hand = hand.palm_normal_hand;
  // R maps hand to root; we want R y_hand = u, R n_hand = v (u perpendicular to v), which fixes R
  // through the two orthonormal triads (y_hand, n_hand, y_hand x n_hand) and (u, v, u x v).
  Matrix3d hand_triad;
  hand_triad << y_hand, n_hand, y_hand.cross(n_hand);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (i == j) continue;
      for (int si : {1, -1}) {
        for (int sj : {1, -1}) {
          const Vector3d u = si * object.rotation.col(i), v = sj * object.rotation.col(j);
          Matrix3d root_triad;
          root_triad << u, v, u.cross(v);
          const Matrix3d r = root_triad * hand_triad.transpose();
          const Vector3d t = StartPosition(hand, object, r);
          all.push_back({r, t, score(r), aperture_m <= 0.0 || 2.0 * object.size(j) <= aperture_m,
                         span_m <= 0.0 || closing_width(r, t) <= span_m, weight_in_grip(r, t)});
        }
      }
    }
  }
  std::stable_sort(all.begin(), all.end(), [](const Scored& a, const Scored& b) {
    // Only starts within 0.3 of every cone (cosine slack) are promoted for their width. Not every
    // fitting start: 143 instead of 141 of 200 random scenes pass at 20.7 instead of 16.1 ms; not
    // only those inside every cone: 120 of 200 (sq-eval batch --count 200 --objects random --robot).
    const bool ca = a.closes && a.score >= -0.3, cb = b.closes && b.score >= -0.3;
    if (ca != cb) return ca;
    const bool wa = a.weighs && a.score >= -0.3, wb = b.weighs && b.score >= -0.3;
    if (wa != wb) return wa;
    const bool pa = a.fits && a.score >= -0.3, pb = b.fits && b.score >= -0.3;
    if (pa != pb) return pa;
    return a.score > b.score;
  });
  std::vector<Start> out;
  for (const auto& s : all) {
    if (static_cast<int>(out.size()) >= count) break;
    out.push_back({s.r, s.t});
  }
  return out;
}

struct StartOutcome {
  Matrix3d r;
  Vector3d t;
  double cost = kInf;          // the optimised objective (surface term + centring term)
  double surface_cost = kInf;  // the surface term alone, mean over the points
  double violation = kInf;
  std::string status;
  std::optional<IkResult> reach;
  GraspMeasures measures;
};

double SurfaceCost(const HandProblem& p, const Matrix3d& r, const Vector3d& t) {
  double f = 0.0;
  for (const Vector3d& h : p.points_hand) {
    const double res = Field(p.object, t + r * h, p.power, nullptr) - 1.0;
    f += res * res;
  }
  return f / p.points_hand.size();
}

double Violation(const HandProblem& p, const Matrix3d& r_start, const double* x) {
  const int m = p.NumConstraints();
  std::vector<double> g(m), lo(m), hi(m);
  p.Evaluate(r_start, x, nullptr, nullptr, g.data(), nullptr);
  p.Bounds(lo.data(), hi.data());
  double v = 0.0;
  for (int k = 0; k < m; ++k) v = std::max({v, lo[k] - g[k], g[k] - hi[k]});
  for (int i = 0; i < 3; ++i) v = std::max({v, p.ws_min[i] - x[i], x[i] - p.ws_max[i]});
  return v;
}

// GraspViewpointOptions::position_root's direction d: from the viewpoint to the model's centre, in the
// support plane when there is one; none without a viewpoint or when d is degenerate (the camera
// straight above the object).
std::optional<Vector3d> ViewDirection(const Superquadric& object, const std::optional<Plane>& table,
                                      const GraspOptions& o) {
  if (!o.viewpoint.position_root) return std::nullopt;
  Vector3d d = object.center - *o.viewpoint.position_root;
  if (table) d -= d.dot(table->normal) * table->normal;
  if (d.norm() < 1e-6) return std::nullopt;
  return d.normalized();
}

HandProblem BuildProblem(const Superquadric& object, const std::optional<Plane>& table, const RobotDescription& robot,
                         const HandDescription& hand, const GraspOptions& o, bool* stretched, Vector3d* size) {
  // H, stretched for lifting (paper III-C-3).
  Vector3d h_size = hand.ellipsoid_size_m;
  *stretched = false;
  // Stretched to the object's largest semi-axis less the table margin: a hand centred on an
  // upright object as long as H would otherwise touch the table with H's end, which the table
  // constraint forbids, and the hand would have to move up by the margin, off-centre.
  const double margin = o.table.margin_m >= 0.0 ? o.table.margin_m : robot.table_margin_m;
  const double stretch_to = object.size.maxCoeff() - (table ? margin : 0.0);
  if (o.hand.stretch_for_lifting && hand.stretch_axis >= 0 && stretch_to > h_size[hand.stretch_axis]) {
    h_size[hand.stretch_axis] = stretch_to;
    *stretched = true;
  }
  *size = h_size;
  const Vector3d c_hand = hand.ellipsoid_center_hand;
  const Matrix3d e = hand.hand_from_ellipsoid;
  // Towards the palm from H's centre, in H's frame (the palm is the hand frame's origin).
  Vector3d towards_palm = e.transpose() * (-c_hand);
  if (towards_palm.norm() < 1e-9) towards_palm = e.transpose() * (-hand.palm_normal_hand);
  const int l = o.hand.num_points > 0 ? o.hand.num_points : hand.num_points;

  HandProblem p;
  p.object = object;
  p.power = o.cost == GraspCost::kInsideOutsidePowerE1;
  for (const Vector3d& q : PalmSidePoints(h_size, towards_palm, l)) p.points_hand.push_back(c_hand + e * q);
  p.table = table;
  p.table_margin_m = o.table.margin_m >= 0.0 ? o.table.margin_m : robot.table_margin_m;
  p.table_points_hand = hand.table_points_hand;
  p.table_exact = o.table.exact_constraint && hand.ellipsoid_epsilon.isApprox(Eigen::Vector2d(1.0, 1.0), 1e-12);
  p.h_size = h_size;
  p.hand_from_ellipsoid = e;
  p.towards_palm_unit = towards_palm.normalized();
  p.palm_clearance_m = o.hand.palm_clearance_m;
  p.cones = hand.cones;
  if (const auto d = ViewDirection(object, table, o))
    p.cones.push_back({"palm_normal (viewpoint)", hand.palm_normal_hand, *d, o.viewpoint.half_angle_rad});
  p.obstacles = o.obstacles;
  p.ws_min = hand.workspace_min_root;
  p.ws_max = hand.workspace_max_root;
  p.centring_weight = o.centring.weight;
  p.centring_scale_m = hand.ellipsoid_size_m.minCoeff();
  p.centring_bound = std::pow(o.centring.tolerance_m / p.centring_scale_m, 2);
  p.c_hand = c_hand;
  p.n_hand = hand.palm_normal_hand;
  return p;
}

// One hand's candidate. surface_grid: SurfaceGrid(object, 16) when a hand's closing width needs it
// (ClosingWidth; shared by the hands), else empty.
GraspCandidate SolveHand(const Superquadric& object, const std::optional<Plane>& table, const RobotDescription& robot,
                         const HandDescription& hand, const GraspOptions& o, const std::vector<Vector3d>& surface_grid,
                         Ipopt::IpoptApplication& app) {
  const auto t0 = Clock::now();
  GraspCandidate c;
  c.hand = hand.name;
  c.cost_form = GraspCostName(o.cost);
  for (const auto& l : hand.arm.links) c.joint_names.push_back(l.name);

  bool stretched = false;
  Vector3d h_size;
  const HandProblem p = BuildProblem(object, table, robot, hand, o, &stretched, &h_size);
  c.stretched = stretched;
  const Vector3d c_hand = hand.ellipsoid_center_hand;
  const Matrix3d e = hand.hand_from_ellipsoid;

  const double span = ClosingSpan(hand, o);
  static const std::vector<Vector3d> kNoSurface;
  const std::vector<Vector3d>& surface = span > 0.0 && hand.has_grip ? surface_grid : kNoSurface;
  const std::vector<Start> starts = StartOrientations(
      hand, p.cones, object, o.starts.count, o.hand.aperture_m, span,
      [&](const Matrix3d& r, const Vector3d& t) { return ClosingWidth(object, surface, hand, r, t); },
      [&](const Matrix3d& r, const Vector3d& t) { return WeightInGrip(object, table, hand, o, r, t).value_or(true); });
  std::vector<StartOutcome> outcomes;
  int best = -1;
  const std::vector<Vector3d> open_hand = OpenHandPoints(hand);
  // Within a hand the cost is the objective the starts minimised.
  auto key = [&](const StartOutcome& a) {
    return PreferenceOf(a.violation, Reached(a.reach, o), true, a.cost, a.measures, o, span);
  };
  // Every preference but the cost met, the aperture and the digits' sweep too: this start ends the
  // search (GraspStartOptions::stop_after_reachable). Not without the aperture: the chain's
  // YcbGelatinBox/5-6 stopped at a first start 0.099-0.103 m wide along the palm normal, whose digits
  // toppled the standing box; trying on, the lowest-cost start is chosen and lifts it.
  std::vector<int> iterations;
  int reachable_found = 0;
  for (std::size_t s = 0; s < starts.size(); ++s) {
    const auto ts = Clock::now();
    // A fresh TNLP per start, not ReOptimizeTNLP on one object per hand: a later start inherits the
    // previous solve's state and takes 117 M instead of 41 M instructions (callgrind, BM_GraspPerHand/8).
    Ipopt::SmartPtr<HandNlp> nlp = new HandNlp(p, starts[s].r, starts[s].t, o.solver.hessian);
    const Ipopt::ApplicationReturnStatus rs = app.OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
    c.solve_time_ms += MsSince(ts);
    StartOutcome out;
    out.r = starts[s].r * RotationFromRotationVector(Vector3d(nlp->x_[3], nlp->x_[4], nlp->x_[5]));
    out.t = Vector3d(nlp->x_[0], nlp->x_[1], nlp->x_[2]);
    out.status = SolverReturnName(nlp->status_);
    int iters = 0;
    if (Ipopt::IsValid(app.Statistics())) iters = app.Statistics()->IterationCount();
    iterations.push_back(iters);
    (void)rs;
    p.Evaluate(starts[s].r, nlp->x_, &out.cost, nullptr, nullptr, nullptr);
    out.surface_cost = SurfaceCost(p, out.r, out.t);
    out.violation = std::isfinite(out.cost) ? Violation(p, starts[s].r, nlp->x_) : kInf;
    GraspMeasures& m = out.measures;
    m.width_m = SuperquadricWidth(object, out.r * hand.palm_normal_hand);
    m.closing_width_m = ClosingWidth(object, surface, hand, out.r, out.t);
    m.pregrasp_clearance_m = PregraspClearance(object, table, hand, open_hand, out.r, out.t);
    m.closing_table_fraction = DigitsMeetTableAt(object, table, hand, out.r, out.t);
    m.weight_in_grip = WeightInGrip(object, table, hand, o, out.r, out.t);
    if (out.violation <= o.solver.feasibility_tolerance) {
      ++c.starts_feasible;
      // The IK only where its answer can change the choice or end the starts: not for a start that,
      // reached, would still rank behind a reachable best and miss a preference (the same choice).
      const GraspPreference if_reached = PreferenceOf(out.violation, true, true, out.cost, m, o, span);
      const bool matters = best < 0 || !Reached(outcomes[best].reach, o) || if_reached.AllMet() ||
                           if_reached < key(outcomes[best]);
      if (o.reachability.check && matters) {
        Isometry3d target = Isometry3d::Identity();
        target.linear() = out.r;
        target.translation() = out.t;
        out.reach = SolveIk(hand.arm, target, o.reachability.ik);
      }
    }
    outcomes.push_back(out);
    if (best < 0 || key(out) < key(outcomes[best])) best = static_cast<int>(s);
    if (out.reach && out.reach->reachable && key(out).AllMet() && ++reachable_found >= o.starts.stop_after_reachable &&
        o.starts.stop_after_reachable > 0)
      break;
  }
  c.starts_tried = static_cast<int>(outcomes.size());
  c.start_chosen = best;
  if (best < 0) {
    c.status = "no_start";
    c.time_ms = MsSince(t0);
    return c;
  }
  const StartOutcome& b = outcomes[best];
  c.root_from_hand.linear() = b.r;
  c.root_from_hand.translation() = b.t;
  c.status = b.status;
  c.iterations = iterations[best];
  c.feasible = b.violation <= o.solver.feasibility_tolerance;
  c.cost = b.surface_cost * object.size.prod();
  c.objective = b.cost;
  {
    const Vector3d n = b.r * hand.palm_normal_hand;
    const Vector3d d = b.t + b.r * c_hand - object.center;
    c.centre_offset_m = (d - d.dot(n) * n).norm();
    c.closing_axis_root = b.r * hand.closing_axis_hand;
    c.closing_span_m = span;
    c.max_aperture_m = hand.max_aperture_m;
    if (hand.has_grip) {
      const Matrix3d hand_from_palm = HandFromPalm(hand);
      Isometry3d root_from_box = Isometry3d::Identity();
      root_from_box.linear() = b.r * hand_from_palm;
      root_from_box.translation() = b.t + b.r * hand_from_palm * (0.5 * (hand.grip_min_palm + hand.grip_max_palm));
      c.root_from_grip_box = root_from_box;
      c.grip_half_size = 0.5 * (hand.grip_max_palm - hand.grip_min_palm);
    }
  }
  c.view_aligned = p.cones.size() > hand.cones.size();
  c.reach = b.reach;

  c.hand_ellipsoid.size = h_size;
  c.hand_ellipsoid.epsilon = hand.ellipsoid_epsilon;
  c.hand_ellipsoid.center = b.t + b.r * c_hand;
  c.hand_ellipsoid.rotation = b.r * e;
  c.root_from_pregrasp = c.root_from_hand;
  c.root_from_pregrasp.translation() = b.t + b.r * hand.pregrasp_offset_hand;
  c.measures = b.measures;
  const double near_limit_rad = std::max(o.reachability.ik.joint_limit_margin_rad, 1e-9);
  if (c.reach) {
    c.joints_near_limit = JointsNearLimits(hand.arm, c.reach->joints_rad, near_limit_rad);
    if (o.reachability.pregrasp) {
      c.pregrasp_reach = SolveIk(hand.arm, c.root_from_pregrasp, o.reachability.ik, c.reach->joints_rad);
      c.pregrasp_joints_near_limit = JointsNearLimits(hand.arm, c.pregrasp_reach->joints_rad, near_limit_rad);
    }
  }

  c.palm_clearance_m = RadialClearance(object, b.t, nullptr);
  c.table_clearance_m = p.TableClearance(b.t, b.r);
  for (const Vector3d& h : p.points_hand) c.points_root.push_back(b.t + b.r * h);
  for (const auto& cone : hand.cones) {
    const double cosine = std::clamp((b.r * cone.axis_hand).dot(cone.direction_root), -1.0, 1.0);
    c.cones.push_back({cone.axis_name, std::acos(cosine), cone.half_angle_rad});
  }
  c.obstacle_value = kInf;
  for (const auto& ob : o.obstacles) {
    c.obstacle_value = std::min(c.obstacle_value, Field(ob, b.t, true, nullptr) - 1.0);
    for (const Vector3d& q : c.points_root) c.obstacle_value = std::min(c.obstacle_value, Field(ob, q, true, nullptr) - 1.0);
  }
  c.in_workspace = (b.t.array() >= hand.workspace_min_root.array() - 1e-9).all() &&
                   (b.t.array() <= hand.workspace_max_root.array() + 1e-9).all();
  c.time_ms = MsSince(t0);
  return c;
}

nlohmann::json PoseJson(const Isometry3d& pose) {
  nlohmann::json j;
  j["position"] = ToJsonArray(pose.translation());
  j["rotation"] = ToJsonArray(Matrix3d(pose.linear()));
  j["quaternion_xyzw"] = ToJsonArray(QuaternionXyzwFromRotation(pose.linear()));
  j["rpy"] = ToJsonArray(RpyFromRotation(pose.linear()));
  j["axis_angle"] = ToJsonArray(AxisAngleFromRotation(pose.linear()));
  return j;
}

// JSON has no infinity: absent values are null.
nlohmann::json Finite(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

}  // namespace

const char* GraspCostName(GraspCost cost) {
  return cost == GraspCost::kInsideOutside ? "inside_outside" : "inside_outside_e1";
}

Status ValidateGraspOptions(const GraspOptions& o) {
  if (o.hand.num_points != 0 && (o.hand.num_points < 3 || o.hand.num_points > 10000))
    return InvalidArgument("hand.num_points: expected 0 (robot file) or 3..10000");
  if (o.starts.count < 1 || o.starts.count > 24) return InvalidArgument("starts.count: expected 1..24");
  if (!(o.hand.palm_clearance_m >= 0.0)) return InvalidArgument("hand.palm_clearance_m: expected >= 0");
  if (!(o.hand.aperture_m >= 0.0) || !std::isfinite(o.hand.aperture_m))
    return InvalidArgument("hand.aperture_m: expected >= 0");
  if (!(o.hand.closing_margin_m >= 0.0) || !std::isfinite(o.hand.closing_margin_m))
    return InvalidArgument("hand.closing_margin_m: expected >= 0");
  if (!std::isfinite(o.hand.pregrasp_clearance_m))
    return InvalidArgument("hand.pregrasp_clearance_m: expected a finite number");
  if (!(o.hand.closing_table_fraction >= 0.0 && o.hand.closing_table_fraction <= 1.0))
    return InvalidArgument("hand.closing_table_fraction: expected 0..1");
  if (!(o.centring.weight >= 0.0)) return InvalidArgument("centring.weight: expected >= 0");
  if (!(o.centring.tolerance_m >= 0.0)) return InvalidArgument("centring.tolerance_m: expected >= 0");
  if (!(o.solver.tolerance > 0.0) || !(o.solver.constraint_tolerance > 0.0) || !(o.solver.feasibility_tolerance > 0.0))
    return InvalidArgument("solver tolerances must be > 0");
  if (o.solver.max_iterations < 1) return InvalidArgument("solver.max_iterations: expected >= 1");
  if (o.starts.stop_after_reachable < 0) return InvalidArgument("starts.stop_after_reachable: expected >= 0");
  if (!(o.reachability.ik.joint_limit_margin_rad >= 0.0) || !std::isfinite(o.reachability.ik.joint_limit_margin_rad))
    return InvalidArgument("reachability.ik.joint_limit_margin_rad: expected >= 0");
  if (o.viewpoint.position_root && !o.viewpoint.position_root->allFinite())
    return InvalidArgument("viewpoint.position_root: expected finite numbers");
  if (o.viewpoint.starts < 1 || o.viewpoint.starts > 24) return InvalidArgument("viewpoint.starts: expected 1..24");
  if (!(o.viewpoint.half_angle_rad > 0.0 && o.viewpoint.half_angle_rad <= kPi))
    return InvalidArgument("viewpoint.half_angle_rad: expected (0, pi]");
  for (std::size_t i = 0; i < o.obstacles.size(); ++i)
    SQ_RETURN_IF_ERROR(ValidateSuperquadric(o.obstacles[i]).WithContext("obstacles[" + std::to_string(i) + "]"));
  return Status::Ok();
}

// The superquadric is the unit ball of the nested norm N(y) = (|(y1, y2)|_p2^p1 + |y3|^p1)^(1/p1)
// of y = x / a (p1 = 2/e1, p2 = 2/e2, both > 1 for exponents in (0, 2)), so its support function
// along u (object frame) is the dual norm at a u: (|(a1 u1, a2 u2)|_q2^q1 + |a3 u3|^q1)^(1/q1),
// q = p / (p - 1) = 2 / (2 - e). Each q-norm is taken with its largest term factored out (q is
// large for exponents near 2).
double SuperquadricWidth(const Superquadric& object, const Vector3d& direction_root) {
  auto qnorm = [](double x, double y, double q) {
    x = std::abs(x), y = std::abs(y);
    const double m = std::max(x, y);
    if (m == 0.0) return 0.0;
    return m * std::pow(std::pow(x / m, q) + std::pow(y / m, q), 1.0 / q);
  };
  const Vector3d u = object.size.cwiseProduct(object.rotation.transpose() * direction_root.normalized());
  const double q1 = 2.0 / (2.0 - object.epsilon(0)), q2 = 2.0 / (2.0 - object.epsilon(1));
  return 2.0 * qnorm(qnorm(u.x(), u.y(), q2), u.z(), q1);
}

double ClosingTableFraction(const Superquadric& object, const std::optional<Plane>& table, const HandDescription& hand,
                            const Isometry3d& root_from_hand) {
  return DigitsMeetTableAt(object, table, hand, root_from_hand.linear(), root_from_hand.translation());
}

std::vector<Vector3d> PalmSidePoints(const Vector3d& size, const Vector3d& towards_palm, int count) {
  // Fibonacci spiral: heights uniform in (0, 1] (area-uniform on the hemisphere, Archimedes),
  // azimuths stepped by the golden angle, so no two points coincide for any count.
  const Vector3d m = towards_palm.normalized();
  const Vector3d a = m.unitOrthogonal(), b = m.cross(a);
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  std::vector<Vector3d> out;
  out.reserve(count);
  for (int k = 0; k < count; ++k) {
    const double z = 1.0 - (k + 0.5) / count;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden * k;
    const Vector3d u = z * m + r * (std::cos(phi) * a + std::sin(phi) * b);
    out.push_back(u.cwiseProduct(size));
  }
  return out;
}

GraspResult ComputeGrasps(const Superquadric& object, const std::optional<Plane>& table_root,
                          const RobotDescription& robot, const std::vector<std::string>& hands,
                          const GraspOptions& o) {
  const auto t0 = Clock::now();
  GraspResult result;
  auto fail = [&](Status st) {
    result.status = st;
    result.message = st.message();
    result.time_ms = MsSince(t0);
    return result;
  };
  if (Status st = ValidateGraspOptions(o); !st.ok()) return fail(st);
  if (Status st = ValidateSuperquadric(object); !st.ok()) return fail(st.WithContext("superquadric"));
  if (robot.table_required && !table_root)
    return fail(InvalidInput("no support plane: " + robot.source +
                             " requires one (give --table FILE or --plane a,b,c,d, or table.plane in the robot file)"));
  std::vector<const HandDescription*> chosen;
  for (const auto& name : hands) {
    const HandDescription* h = robot.FindHand(name);
    if (!h) return fail(InvalidArgument("no hand '" + name + "' in " + robot.source));
    chosen.push_back(h);
  }
  if (chosen.empty()) return fail(InvalidArgument("no hand to try"));
  // An object that no hand's workspace box can touch is an input error, not an infeasible grasp:
  // the model is probably in the wrong frame.
  bool any_near = false;
  for (const auto* h : chosen) {
    const double reach = object.size.maxCoeff() + 2.0 * h->ellipsoid_size_m.maxCoeff();
    const Vector3d nearest = object.center.cwiseMax(h->workspace_min_root).cwiseMin(h->workspace_max_root);
    if ((nearest - object.center).norm() <= reach) any_near = true;
  }
  if (!any_near)
    return fail(InvalidInput("the superquadric (centre " + std::to_string(object.center.x()) + ", " +
                             std::to_string(object.center.y()) + ", " + std::to_string(object.center.z()) +
                             " in the root frame) is outside every hand's workspace in " + robot.source +
                             "; is the frame right (root_from_camera)?"));
  if (table_root && table_root->SignedDistance(object.center) <= 0.0)
    return fail(InvalidInput("the superquadric's centre is below the support plane (is the plane's normal flipped?)"));

  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetStringValue("mu_strategy", o.solver.adaptive_mu ? "adaptive" : "monotone");
  app->Options()->SetNumericValue("tol", o.solver.tolerance);
  app->Options()->SetNumericValue("constr_viol_tol", o.solver.constraint_tolerance);
  app->Options()->SetNumericValue("acceptable_tol", 1e-4);
  app->Options()->SetIntegerValue("max_iter", o.solver.max_iterations);
  // The dense KKT solver (ipopt_dense_solver.h): MUMPS's fixed cost per factorisation would
  // dominate these ~40 x 40 systems by a factor of a hundred.
  if (o.solver.dense_kkt_solver && RegisterIpoptDenseSolver()) app->Options()->SetStringValue("linear_solver", "ma27");
  if (app->Initialize("") != Ipopt::Solve_Succeeded) return fail(Internal("Ipopt could not be initialised"));

  const std::optional<Vector3d> view = ViewDirection(object, table_root, o);
  auto good = [&](const GraspCandidate& g) {
    return g.feasible && (!o.reachability.check || (g.reach && g.reach->reachable));
  };
  GraspOptions with_view = o;
  with_view.starts.count = std::min(o.starts.count, o.viewpoint.starts);
  GraspOptions without_view = o;
  without_view.viewpoint.position_root.reset();
  // The model's surface points for the closing width within the grip (ClosingWidth), once for all hands.
  bool grid_needed = false;
  for (const auto* h : chosen) grid_needed = grid_needed || (ClosingSpan(*h, o) > 0.0 && h->has_grip);
  const std::vector<Vector3d> surface_grid = grid_needed ? SurfaceGrid(object, 16) : std::vector<Vector3d>{};
  bool any_good = false;
  for (const auto* h : chosen) {
    result.grasps.push_back(SolveHand(object, table_root, robot, *h, view ? with_view : o, surface_grid, *app));
    any_good = any_good || good(result.grasps.back());
  }
  // The view cone left no hand a feasible, reachable grasp: every hand again without it. Not only
  // the hands that failed: the same pass rate at ~1.5x the CPU, since another hand's view-aligned
  // grasp is chosen anyway (grasp_bench --fitted-view scenes).
  for (std::size_t i = 0; view && i < chosen.size(); ++i) {
    GraspCandidate& g = result.grasps[i];
    if (!any_good) {
      const double spent_ms = g.time_ms;
      g = SolveHand(object, table_root, robot, *chosen[i], without_view, surface_grid, *app);
      g.time_ms += spent_ms;
    }
    g.view_angle_rad = std::acos(std::clamp((g.root_from_hand.linear() * chosen[i]->palm_normal_hand).dot(*view), -1.0, 1.0));
  }

  // Among the hands the cost is Eq. 3's (the objectives differ by each hand's centring term).
  auto rank = [&](int i) {
    const auto& g = result.grasps[i];
    return PreferenceOf(g.feasible ? 0.0 : kInf, Reached(g.reach, o), !view || g.view_aligned, g.cost, g.measures, o,
                        g.closing_span_m);
  };
  grasp_internal::ChooseBest(&result, rank, o.reachability.check,
                             "no feasible grasp: no start of any hand met every constraint (palm outside the "
                             "object, hand ellipsoid above the table, approach cones, workspace)");
  result.time_ms = MsSince(t0);
  return result;
}

namespace {

// The "reachability" block of one IK solution.
nlohmann::json ReachabilityJson(const IkResult& ik, const std::vector<std::string>& names,
                                const std::vector<JointNearLimit>& near_limit) {
  nlohmann::json joints = nlohmann::json::object();
  for (std::size_t i = 0; i < names.size() && i < static_cast<std::size_t>(ik.joints_rad.size()); ++i)
    joints[names[i]] = ik.joints_rad[i];
  nlohmann::json near = nlohmann::json::array();
  for (const JointNearLimit& j : near_limit)
    near.push_back({{"name", j.name}, {"value_rad", j.value_rad}, {"limit_rad", j.limit_rad}, {"margin_rad", j.margin_rad}});
  return {{"reachable", ik.reachable},
          {"position_error_m", ik.position_error_m},
          {"orientation_error_rad", ik.orientation_error_rad},
          {"joint_angles_rad", ToJsonArray(ik.joints_rad)},
          {"joints", joints},
          {"joints_near_limit", near},
          {"time_ms", ik.time_ms}};
}

}  // namespace

nlohmann::json GraspResultToJson(const GraspResult& r, const Superquadric& object_input,
                                 const std::optional<Plane>& table_input, const Isometry3d& root_from_input) {
  const Isometry3d input_from_root = root_from_input.inverse();
  const bool same_frame = root_from_input.isApprox(Isometry3d::Identity(), 1e-12);
  nlohmann::json doc;
  doc["best"] = r.best >= 0 ? nlohmann::json(r.best) : nlohmann::json(nullptr);
  doc["status"] = r.status.ok() ? "ok" : StatusCodeName(r.status.code());
  if (!r.message.empty()) doc["message"] = r.message;
  doc["frame"] = same_frame ? "root" : "input";
  if (!same_frame) doc["root_from_input"] = ToJsonArray(Eigen::Matrix4d(root_from_input.matrix()));
  doc["grasps"] = nlohmann::json::array();
  for (const auto& c : r.grasps) {
    nlohmann::json g;
    g["hand"] = c.hand;
    const Isometry3d pose = input_from_root * c.root_from_hand;
    const nlohmann::json pose_json = PoseJson(pose);
    for (auto it = pose_json.begin(); it != pose_json.end(); ++it) g[it.key()] = it.value();
    Superquadric h = c.hand_ellipsoid;
    h.center = input_from_root * h.center;
    h.rotation = input_from_root.linear() * h.rotation;
    g["hand_ellipsoid"] = {{"size", ToJsonArray(h.size)},
                           {"epsilon", ToJsonArray(h.epsilon)},
                           {"center", ToJsonArray(h.center)},
                           {"rotation", ToJsonArray(h.rotation)},
                           {"stretched", c.stretched}};
    const Isometry3d pre = input_from_root * c.root_from_pregrasp;
    g["pregrasp"] = PoseJson(pre);
    g["pregrasp"]["clearance_m"] = Finite(c.measures.pregrasp_clearance_m);
    if (c.measures.weight_in_grip) g["weight_in_grip"] = *c.measures.weight_in_grip;
    if (c.pregrasp_reach)
      g["pregrasp"]["reachability"] = ReachabilityJson(*c.pregrasp_reach, c.joint_names, c.pregrasp_joints_near_limit);
    g["cost"] = Finite(c.cost);
    g["cost_form"] = c.cost_form;
    g["objective"] = Finite(c.objective);
    g["centre_offset_m"] = c.centre_offset_m;
    if (c.max_aperture_m > 0.0) {  // the robot file declares the hand's closing axis and span
      g["closing_axis"] = ToJsonArray(Vector3d(input_from_root.linear() * c.closing_axis_root));
      g["closing_width_m"] = c.measures.closing_width_m;
      g["closing_span_m"] = c.closing_span_m > 0.0 ? nlohmann::json(c.closing_span_m) : nlohmann::json(nullptr);
      g["max_aperture_m"] = c.max_aperture_m;
      if (c.root_from_grip_box) {
        const Isometry3d box = input_from_root * *c.root_from_grip_box;
        g["grip_box"] = {{"center", ToJsonArray(Vector3d(box.translation()))},
                         {"rotation", ToJsonArray(Matrix3d(box.linear()))},
                         {"half_size", ToJsonArray(c.grip_half_size)}};
      }
    }
    g["closing_table_fraction"] = c.measures.closing_table_fraction;
    if (c.view_angle_rad)
      g["viewpoint"] = {{"aligned", c.view_aligned}, {"palm_normal_angle_rad", *c.view_angle_rad}};
    g["status"] = c.status;
    g["time_ms"] = c.time_ms;
    g["solve_time_ms"] = c.solve_time_ms;
    g["iterations"] = c.iterations;
    g["feasible"] = c.feasible;
    g["starts"] = {{"tried", c.starts_tried}, {"feasible", c.starts_feasible}, {"chosen", c.start_chosen}};
    nlohmann::json cones = nlohmann::json::array();
    for (const auto& cv : c.cones)
      cones.push_back({{"axis", cv.axis}, {"angle_rad", cv.angle_rad}, {"half_angle_rad", cv.half_angle_rad}});
    g["constraints"] = {{"palm_clearance_m", Finite(c.palm_clearance_m)},
                        {"table_clearance_m", Finite(c.table_clearance_m)},
                        {"obstacle_clearance", Finite(c.obstacle_value)},
                        {"in_workspace", c.in_workspace},
                        {"approach_cones", cones}};
    if (c.reach) {
      g["reachability"] = ReachabilityJson(*c.reach, c.joint_names, c.joints_near_limit);
    } else {
      g["reachability"] = nullptr;
    }
    if (!same_frame) {
      g["root"] = PoseJson(c.root_from_hand);
      g["root"]["pregrasp"] = PoseJson(c.root_from_pregrasp);
    }
    doc["grasps"].push_back(g);
  }
  doc["superquadric"] = SuperquadricToJson(object_input);
  if (table_input) doc["plane"] = ToJsonArray(table_input->Coefficients());
  doc["time_ms"] = r.time_ms;
  return doc;
}

Expected<GraspProblemEvaluation> EvaluateGraspProblem(const Superquadric& object, const std::optional<Plane>& table,
                                                       const RobotDescription& robot, const HandDescription& hand,
                                                       const GraspOptions& o, const Matrix3d& r_start,
                                                       const Eigen::Matrix<double, 6, 1>& x) {
  SQ_RETURN_IF_ERROR(ValidateGraspOptions(o));
  bool stretched;
  Vector3d size;
  const HandProblem p = BuildProblem(object, table, robot, hand, o, &stretched, &size);
  GraspProblemEvaluation ev;
  const int m = p.NumConstraints();
  ev.constraints.resize(m);
  ev.lower.resize(m);
  ev.upper.resize(m);
  std::vector<double> jac(6 * m);
  p.Evaluate(r_start, x.data(), &ev.objective, ev.gradient.data(), ev.constraints.data(), jac.data());
  p.Bounds(ev.lower.data(), ev.upper.data());
  ev.jacobian = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor>>(jac.data(), m, 6);
  return ev;
}

TriangleMesh GraspMesh(const GraspCandidate& c, const Isometry3d& input_from_root) {
  Superquadric h = c.hand_ellipsoid;
  h.center = input_from_root * h.center;
  h.rotation = input_from_root.linear() * h.rotation;
  TriangleMesh mesh = MeshSuperquadric(h, 16);
  mesh.Paint(200, 200, 60);
  const Isometry3d pose = input_from_root * c.root_from_hand;
  const std::uint8_t colors[3][3] = {{230, 40, 40}, {40, 200, 40}, {40, 80, 230}};
  for (int a = 0; a < 3; ++a) {
    TriangleMesh axis = MakeSegmentMesh(pose.translation(), pose.translation() + 0.1 * pose.linear().col(a), 0.004);
    axis.Paint(colors[a][0], colors[a][1], colors[a][2]);
    mesh.Append(axis);
  }
  return mesh;
}

}  // namespace sq
