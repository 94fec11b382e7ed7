#include "sq/grasp/kinematics.h"

#include <chrono>
#include <cmath>
#include <limits>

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
  // Joint i turns about z of frame i-1; its column is [z x (p_end - o), z].
  const int n = NumJoints();
  std::vector<Isometry3d> frames;
  frames.reserve(n + 1);
  Isometry3d t = base;
  frames.push_back(t);
  for (int i = 0; i < n; ++i) {
    t = t * DhTransform(links[i], q[i]);
    frames.push_back(t);
  }
  const Vector3d p_end = (t * tool).translation();
  Eigen::Matrix<double, 6, Eigen::Dynamic> j(6, n);
  for (int i = 0; i < n; ++i) {
    const Vector3d z = frames[i].linear().col(2);
    j.block<3, 1>(0, i) = z.cross(p_end - frames[i].translation());
    j.block<3, 1>(3, i) = z;
  }
  return j;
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

IkResult SolveIk(const DhChain& chain, const Isometry3d& target, const IkOptions& o, const Eigen::VectorXd& initial) {
  const auto t0 = std::chrono::steady_clock::now();
  const int n = chain.NumJoints();
  const Eigen::VectorXd lo = chain.MinLimits(), hi = chain.MaxLimits();
  const double k = o.orientation_weight_m_per_rad;

  auto errors = [&](const Isometry3d& reached, double* pos, double* ori) {
    *pos = (target.translation() - reached.translation()).norm();
    *ori = RotationAngleBetween(reached.linear(), target.linear());
  };

  IkResult best;
  double best_score = std::numeric_limits<double>::infinity();
  for (int s = 0; s <= o.extra_starts; ++s) {
    Eigen::VectorXd q(n);
    if (s == 0) {
      q = initial.size() == n ? initial.cwiseMax(lo).cwiseMin(hi) : chain.MidRange();
    } else {
      for (int i = 0; i < n; ++i) q[i] = lo[i] + (hi[i] - lo[i]) * (0.15 + 0.7 * RadicalInverse(s, kPrimes[i % 16]));
    }
    int it = 0;
    for (; it < o.max_iterations; ++it) {
      const Isometry3d reached = chain.Forward(q);
      Eigen::Matrix<double, 6, 1> e;
      e.head<3>() = target.translation() - reached.translation();
      // Orientation error as the rotation vector of R_target R^T (root frame), weighted.
      e.tail<3>() = k * RotationVectorFromRotation(target.linear() * reached.linear().transpose());
      double pos, ori;
      errors(reached, &pos, &ori);
      if (pos < o.position_tolerance_m && (k == 0.0 || ori < o.orientation_tolerance_rad)) break;
      Eigen::Matrix<double, 6, Eigen::Dynamic> j = chain.Jacobian(q);
      j.bottomRows<3>() *= k;
      const Eigen::Matrix<double, 6, 6> jjt =
          j * j.transpose() + o.damping * o.damping * Eigen::Matrix<double, 6, 6>::Identity();
      Eigen::VectorXd dq = j.transpose() * jjt.ldlt().solve(e);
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
    if (score < best_score) {
      best_score = score;
      best.joints_rad = q;
      best.reached = reached;
      best.position_error_m = pos;
      best.orientation_error_rad = ori;
    }
    best.reachable = best.position_error_m < o.reachable_position_m &&
                     best.orientation_error_rad < o.reachable_orientation_rad;
    if (pos < o.position_tolerance_m && ori < o.orientation_tolerance_rad) break;
  }
  best.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return best;
}

}  // namespace sq
