#include "sq/grasp/kinematics.h"

#include <chrono>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

namespace sq {
namespace {

// One standard DH link: Rz(theta) Tz(d) Tx(a) Rx(alpha).
Isometry3d DhTransform(const DhLink& link, double q) {
  const double th = q + link.offset_rad;
  const double ct = std::cos(th), st = std::sin(th);
  const double ca = std::cos(link.alpha_rad), sa = std::sin(link.alpha_rad);
  Isometry3d t = Isometry3d::Identity();
  t.linear() << ct, -st * ca, st * sa,  //
      st, ct * ca, -ct * sa,            //
      0.0, sa, ca;
  t.translation() << link.a_m * ct, link.a_m * st, link.d_m;
  return t;
}

// Van der Corput radical inverse in base b: a deterministic, evenly spread fraction in [0, 1).
double RadicalInverse(int index, int base) {
  double f = 1.0, r = 0.0;
  for (int i = index; i > 0; i /= base) {
    f /= base;
    r += f * (i % base);
  }
  return r;
}

constexpr int kPrimes[] = {2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53};

// The joint-limit margin of link i: the option, at most half the joint's range.
double LinkMargin(const DhLink& l, double margin) { return std::min(margin, 0.5 * (l.max_rad - l.min_rad)); }

// The joint motion that halves every joint's shortfall from its margin (a Gauss-Newton step on the
// joint-limit cost, damped by one half): towards the inside, zero for joints clear of their limits.
Eigen::VectorXd MarginStep(const DhChain& chain, const Eigen::VectorXd& q, double margin) {
  Eigen::VectorXd z = Eigen::VectorXd::Zero(chain.NumJoints());
  if (margin <= 0.0) return z;
  for (int i = 0; i < chain.NumJoints(); ++i) {
    const DhLink& l = chain.links[i];
    const double m = LinkMargin(l, margin);
    const double below = q[i] - l.min_rad, above = l.max_rad - q[i];
    if (below < m && below <= above) z[i] = 0.5 * (m - below);
    else if (above < m) z[i] = -0.5 * (m - above);
  }
  return z;
}

// z projected onto the null space of the task Jacobian j, jjt = j j^T (exact, rank from the singular values), so
// that it moves no joint combination the pose depends on. The singular vectors of j = U S V^T come
// from the 6 x 6 eigenproblem j j^T = U S^2 U^T: the right ones are v_r = j^T u_r / s_r, so
// z - sum v_r v_r^T z = z - sum j^T u_r (u_r^T j z) / s_r^2 over s_r > 1e-6 max(1, s_max). Not an
// SVD of j: it took a fifth of grasp_bench --defaults-only's CPU (perf).
Eigen::VectorXd NullSpaceProjection(const Eigen::Matrix<double, 6, Eigen::Dynamic>& j, const Eigen::Matrix<double, 6, 6>& jjt,
                                    const Eigen::VectorXd& z) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(jjt);
  const Eigen::Matrix<double, 6, 1>& s2 = eig.eigenvalues();  // ascending
  const Eigen::Matrix<double, 6, 1> jz = j * z;
  Eigen::Matrix<double, 6, 1> w = Eigen::Matrix<double, 6, 1>::Zero();
  for (int r = 0; r < 6; ++r)
    if (s2[r] > 1e-12 * std::max(1.0, s2[5])) w += eig.eigenvectors().col(r) * (eig.eigenvectors().col(r).dot(jz) / s2[r]);
  return z - j.transpose() * w;
}

// The frames of a chain at q: base, base T_1, ..., base T_1 ... T_n (DhChain::Forward without the
// tool), from which both the end pose and the Jacobian are read (one pass of DH transforms).
std::vector<Isometry3d> ChainFrames(const DhChain& chain, const Eigen::VectorXd& q) {
  std::vector<Isometry3d> frames;
  frames.reserve(chain.NumJoints() + 1);
  Isometry3d t = chain.base;
  frames.push_back(t);
  for (int i = 0; i < chain.NumJoints(); ++i) {
    t = t * DhTransform(chain.links[i], q[i]);
    frames.push_back(t);
  }
  return frames;
}

// Joint i turns about z of frame i-1; its column is [z x (p_end - o), z].
Eigen::Matrix<double, 6, Eigen::Dynamic> JacobianOfFrames(const std::vector<Isometry3d>& frames, const Vector3d& p_end) {
  const int n = static_cast<int>(frames.size()) - 1;
  Eigen::Matrix<double, 6, Eigen::Dynamic> j(6, n);
  for (int i = 0; i < n; ++i) {
    const Vector3d z = frames[i].linear().col(2);
    j.block<3, 1>(0, i) = z.cross(p_end - frames[i].translation());
    j.block<3, 1>(3, i) = z;
  }
  return j;
}

}  // namespace

Isometry3d DhChain::Forward(const Eigen::VectorXd& q) const {
  Isometry3d t = base;
  for (int i = 0; i < NumJoints(); ++i) t = t * DhTransform(links[i], q[i]);
  return t * tool;
}

std::vector<Vector3d> DhChain::JointPositions(const Eigen::VectorXd& q) const {
  std::vector<Vector3d> out{base.translation()};
  Isometry3d t = base;
  for (int i = 0; i < NumJoints(); ++i) {
    t = t * DhTransform(links[i], q[i]);
    out.push_back(t.translation());
  }
  out.push_back((t * tool).translation());
  return out;
}

Eigen::Matrix<double, 6, Eigen::Dynamic> DhChain::Jacobian(const Eigen::VectorXd& q) const {
  const std::vector<Isometry3d> frames = ChainFrames(*this, q);
  return JacobianOfFrames(frames, (frames.back() * tool).translation());
}

Eigen::VectorXd DhChain::MinLimits() const {
  Eigen::VectorXd v(NumJoints());
  for (int i = 0; i < NumJoints(); ++i) v[i] = links[i].min_rad;
  return v;
}
Eigen::VectorXd DhChain::MaxLimits() const {
  Eigen::VectorXd v(NumJoints());
  for (int i = 0; i < NumJoints(); ++i) v[i] = links[i].max_rad;
  return v;
}
Eigen::VectorXd DhChain::MidRange() const { return 0.5 * (MinLimits() + MaxLimits()); }

Status ValidateDhChain(const DhChain& chain) {
  if (chain.links.empty()) return InvalidInput("expected at least one link");
  for (int i = 0; i < chain.NumJoints(); ++i) {
    const DhLink& l = chain.links[i];
    const std::string where = "links[" + std::to_string(i) + "] (" + l.name + ")";
    if (!std::isfinite(l.a_m) || !std::isfinite(l.d_m) || !std::isfinite(l.alpha_rad) || !std::isfinite(l.offset_rad))
      return InvalidInput(where + ": DH parameters must be finite");
    if (!std::isfinite(l.min_rad) || !std::isfinite(l.max_rad) || l.min_rad > l.max_rad)
      return InvalidInput(where + ": expected finite joint limits with min <= max");
  }
  return Status::Ok();
}

std::vector<JointNearLimit> JointsNearLimits(const DhChain& chain, const Eigen::VectorXd& q, double within_rad) {
  std::vector<JointNearLimit> out;
  for (int i = 0; i < chain.NumJoints() && i < q.size(); ++i) {
    const DhLink& l = chain.links[i];
    const double below = std::max(0.0, q[i] - l.min_rad), above = std::max(0.0, l.max_rad - q[i]);
    const double d = std::min(below, above);
    if (d <= within_rad) out.push_back({i, l.name, q[i], below <= above ? l.min_rad : l.max_rad, d});
  }
  return out;
}

double JointLimitCost(const DhChain& chain, const Eigen::VectorXd& q, double margin_rad) {
  if (margin_rad <= 0.0) return 0.0;
  double cost = 0.0;
  for (int i = 0; i < chain.NumJoints() && i < q.size(); ++i) {
    const DhLink& l = chain.links[i];
    const double m = LinkMargin(l, margin_rad);
    const double d = std::min(q[i] - l.min_rad, l.max_rad - q[i]);
    if (m > 0.0 && d < m) cost += std::pow((m - d) / m, 2);
  }
  return cost;
}

namespace {

IkResult SolveIkStarts(const DhChain& chain, const Isometry3d& target, const IkOptions& o, const Eigen::VectorXd& initial) {
  const int n = chain.NumJoints();
  const Eigen::VectorXd lo = chain.MinLimits(), hi = chain.MaxLimits();
  const double k = o.orientation_weight_m_per_rad;

  auto errors = [&](const Isometry3d& reached, double* pos, double* ori) {
    *pos = (target.translation() - reached.translation()).norm();
    *ori = RotationAngleBetween(reached.linear(), target.linear());
  };

  // Starts meeting the tolerances rank by the joint-limit cost, then all by the weighted error.
  auto converged = [&](double pos, double ori) {
    return pos < o.position_tolerance_m && (k == 0.0 || ori < o.orientation_tolerance_rad);
  };
  IkResult best;
  double best_score = std::numeric_limits<double>::infinity();
  bool best_converged = false;
  for (int s = 0; s <= o.extra_starts; ++s) {
    Eigen::VectorXd q(n);
    if (s == 0) {
      q = initial.size() == n ? initial.cwiseMax(lo).cwiseMin(hi) : chain.MidRange();
    } else {
      for (int i = 0; i < n; ++i) q[i] = lo[i] + (hi[i] - lo[i]) * (0.15 + 0.7 * RadicalInverse(s, kPrimes[i % 16]));
    }
    int it = 0, stalled = 0;
    double last_cost = std::numeric_limits<double>::infinity();
    for (; it < o.max_iterations; ++it) {
      const std::vector<Isometry3d> frames = ChainFrames(chain, q);
      const Isometry3d reached = frames.back() * chain.tool;
      Eigen::Matrix<double, 6, 1> e;
      e.head<3>() = target.translation() - reached.translation();
      // Orientation error as the rotation vector of R_target R^T (root frame), weighted.
      e.tail<3>() = k * RotationVectorFromRotation(target.linear() * reached.linear().transpose());
      double pos, ori;
      errors(reached, &pos, &ori);
      const Eigen::VectorXd z = MarginStep(chain, q, o.joint_limit_margin_rad);
      const bool task_done = converged(pos, ori);
      if (task_done && z.cwiseAbs().maxCoeff() < 1e-6) break;
      // The pose reached and the joint-limit cost no longer falling (by 1e-4 over 3 steps): done.
      if (z.cwiseAbs().maxCoeff() > 0.0) {
        const double cost = JointLimitCost(chain, q, o.joint_limit_margin_rad);
        stalled = task_done && cost > last_cost - 1e-4 ? stalled + 1 : 0;
        if (stalled >= 3) break;
        last_cost = std::min(last_cost, cost);
      }
      Eigen::Matrix<double, 6, Eigen::Dynamic> j = JacobianOfFrames(frames, reached.translation());
      j.bottomRows<3>() *= k;
      const Eigen::Matrix<double, 6, 6> jjt = j * j.transpose();
      Eigen::VectorXd dz = Eigen::VectorXd::Zero(n);
      if (z.cwiseAbs().maxCoeff() > 0.0) {
        dz = NullSpaceProjection(j, jjt, z);
        // Nothing left to gain within the limits: the task pins the joints in their margins.
        if (task_done && dz.cwiseAbs().maxCoeff() < 1e-5) break;
      }
      const Eigen::Matrix<double, 6, 6> damped = jjt + o.damping * o.damping * Eigen::Matrix<double, 6, 6>::Identity();
      Eigen::VectorXd dq = j.transpose() * damped.ldlt().solve(e) + dz;
      // Keep steps small enough for the linearisation (0.3 rad per joint at most).
      const double m = dq.cwiseAbs().maxCoeff();
      if (m > 0.3) dq *= 0.3 / m;
      q = (q + dq).cwiseMax(lo).cwiseMin(hi);
    }
    best.iterations += it;
    const Isometry3d reached = chain.Forward(q);
    double pos, ori;
    errors(reached, &pos, &ori);
    const double score = pos + k * ori;
    const bool conv = converged(pos, ori);
    const double limit_cost = JointLimitCost(chain, q, o.joint_limit_margin_rad);
    const bool better = conv != best_converged ? conv
                        : conv && limit_cost != best.limit_cost ? limit_cost < best.limit_cost
                                                                : score < best_score;
    if (best.joints_rad.size() == 0 || better) {
      best_score = score;
      best_converged = conv;
      best.joints_rad = q;
      best.reached = reached;
      best.position_error_m = pos;
      best.orientation_error_rad = ori;
      best.limit_cost = limit_cost;
    }
    best.reachable = best.position_error_m < o.reachable_position_m &&
                     best.orientation_error_rad < o.reachable_orientation_rad;
    if (best_converged && best.limit_cost == 0.0) break;
  }
  return best;
}

}  // namespace

IkResult SolveIk(const DhChain& chain, const Isometry3d& target, const IkOptions& o, const Eigen::VectorXd& initial) {
  const auto t0 = std::chrono::steady_clock::now();
  IkResult r = SolveIkStarts(chain, target, o, initial);
  const bool converged = r.position_error_m < o.position_tolerance_m &&
                         (o.orientation_weight_m_per_rad == 0.0 || r.orientation_error_rad < o.orientation_tolerance_rad);
  if (o.joint_limit_margin_rad > 0.0 && !converged) {
    // A pose not met within the tolerances: the margin's null-space motion may have led a start
    // into another basin (measured: a pregrasp 11 mm off, reachable without the margin), so the
    // search without it is kept when it gets closer.
    IkOptions plain = o;
    plain.joint_limit_margin_rad = 0.0;
    IkResult r0 = SolveIkStarts(chain, target, plain, initial);
    const double k = o.orientation_weight_m_per_rad;
    r0.iterations += r.iterations;
    if (r0.position_error_m + k * r0.orientation_error_rad < r.position_error_m + k * r.orientation_error_rad) {
      r0.limit_cost = JointLimitCost(chain, r0.joints_rad, o.joint_limit_margin_rad);
      r = r0;
    } else {
      r.iterations = r0.iterations;
    }
  }
  r.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace sq
