// The visible-coverage term of FitOptions::coverage.viewpoint (fit_coverage.h).
//
// The nearest observed point of each sample comes from PointGrid (fit_grid.h).
#include "fit_coverage.h"

#include "fit_grid.h"

#include <algorithm>
#include <cmath>


#include "sq/core/geometry.h"
#include "sq/core/superquadric.h"

namespace sq::internal {

Vector3d CoverageSample(const FitFrame& frame, const Vector3d& u, CoverageJacobian* jacobian) {
  // s = u G, G = F1(u; e)^(-e1/2); x_obj = a o s; X = R x_obj + t. With l_k = ln|u_k|:
  //   F1 = g^(e2/e1) + exp(2 l3 / e1), g = exp(2 l1 / e2) + exp(2 l2 / e2),
  //   dF1/de1 = -(e2/e1^2) g^(e2/e1) ln g - (2/e1^2) exp(2 l3 / e1) l3,
  //   dF1/de2 = g^(e2/e1) ln g / e1 - (2/(e1 e2)) g^(e2/e1 - 1) (exp(2 l1 / e2) l1 + exp(2 l2 / e2) l2),
  // written with exp and log instead of std::pow (evaluated for every sample at every iteration).
  const double e1 = frame.epsilon[0], e2 = frame.epsilon[1];
  const double l0 = std::log(std::abs(u[0])), l1 = std::log(std::abs(u[1])), l2 = std::log(std::abs(u[2]));
  const double pw0 = std::exp(2.0 / e2 * l0), pw1 = std::exp(2.0 / e2 * l1), pw2 = std::exp(2.0 / e1 * l2);
  const double g = pw0 + pw1;
  const double log_g = std::log(g);
  const double gq = std::exp(e2 / e1 * log_g);
  const double f = gq + pw2;
  const double log_f = std::log(f);
  const double big_g = std::exp(-0.5 * e1 * log_f);
  const Vector3d s = big_g * u;
  const Vector3d x_obj = frame.size.cwiseProduct(s);
  if (jacobian != nullptr) {
    CoverageJacobian& j = *jacobian;
    const double df_de1 = -(e2 / (e1 * e1)) * gq * log_g - (2.0 / (e1 * e1)) * pw2 * l2;
    const double df_de2 = gq * log_g / e1 - (2.0 / (e1 * e2)) * (gq / g) * (pw0 * l0 + pw1 * l1);
    // dG/de1 = G (-ln F1 / 2 - (e1 / 2) dF1/de1 / F1), dG/de2 = -G (e1 / 2) dF1/de2 / F1.
    const double dg_de1 = big_g * (-0.5 * log_f - 0.5 * e1 * df_de1 / f);
    const double dg_de2 = -big_g * 0.5 * e1 * df_de2 / f;
    const Vector3d au = frame.rotation * frame.size.cwiseProduct(u);
    for (int k = 0; k < 3; ++k) j.col(kFitSize + k) = frame.rotation.col(k) * s[k];
    j.col(kFitEpsilon) = au * dg_de1;
    j.col(kFitEpsilon + 1) = au * dg_de2;
    j.block<3, 3>(0, kFitCenter).setIdentity();
    // R(w + dw) = R exp([J_r dw]x): dX/dw = -R [x_obj]x J_r(w).
    j.block<3, 3>(0, kFitRotation) = -frame.rotation * Skew(x_obj) * frame.right_jacobian;
  }
  return frame.rotation * x_obj + frame.center;
}

namespace {

// The residual of a sample at x with dX/dx, against the target q.
double SampleResidual(const Vector3d& x, const CoverageJacobian* dx, const Vector3d& target, double dead_zone,
                      double cap, double share, FitJacobianRow* jacobian) {
  const Vector3d e = x - target;
  const double d = e.norm();
  const double r = d - dead_zone;
  if (!(r > 0.0)) {
    if (jacobian != nullptr) jacobian->setZero();
    return 0.0;
  }
  // r~ = sqrt(share) c r / sqrt(r^2 + c^2) = sqrt(share rho(r^2)); dr~/dr = sqrt(share) c^3 / (r^2 + c^2)^(3/2).
  const double root_share = std::sqrt(share);
  const double c2 = cap * cap;
  const double denom = std::sqrt(r * r + c2);
  if (jacobian != nullptr) {
    const double factor = root_share * cap * c2 / (denom * denom * denom);
    *jacobian = (factor / d) * e.transpose() * (*dx);
  }
  return root_share * cap * r / denom;
}

}  // namespace

double CoverageResidual(const FitFrame& frame, const Vector3d& u, const Vector3d& target, double dead_zone,
                        double cap, double share, FitJacobianRow* jacobian) {
  CoverageJacobian dx;
  const Vector3d x = CoverageSample(frame, u, jacobian != nullptr ? &dx : nullptr);
  return SampleResidual(x, &dx, target, dead_zone, cap, share, jacobian);
}

struct CoverageTerm::Tree : PointGrid {};

CoverageTerm::CoverageTerm(const std::vector<Vector3d>& targets, const Vector3d& camera, int per_face,
                           double dead_zone_factor, double cap, double weight)
    : targets_(targets), tree_(new Tree), camera_(camera), cap_(cap), weight_(weight) {
  tree_->Build(targets);
  // d0 from the median nearest-neighbour distance between the observed points.
  std::vector<double> nn;
  nn.reserve(targets.size());
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const int j = tree_->Nearest(targets[i], static_cast<int>(i));
    if (j >= 0) nn.push_back((targets[static_cast<std::size_t>(j)] - targets[i]).norm());
  }
  if (!nn.empty()) {
    std::nth_element(nn.begin(), nn.begin() + static_cast<std::ptrdiff_t>(nn.size() / 2), nn.end());
    dead_zone_ = dead_zone_factor * nn[nn.size() / 2];
  }
  // Cell centres of an n x n grid on each face of [-1, 1]^3, with half-cell steps along the face.
  const int n = std::max(per_face, 1);
  const double h = 1.0 / n;
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    for (double sign : {-1.0, 1.0}) {
      for (int a = 0; a < n; ++a) {
        for (int b = 0; b < n; ++b) {
          Vector3d u;
          u[k] = sign;
          u[i] = -1.0 + (2 * a + 1) * h;
          u[j] = -1.0 + (2 * b + 1) * h;
          Eigen::Matrix<double, 3, 2> t = Eigen::Matrix<double, 3, 2>::Zero();
          t(i, 0) = h;
          t(j, 1) = h;
          directions_.push_back(u);
          tangents_.push_back(t);
        }
      }
    }
  }
}

CoverageTerm::~CoverageTerm() = default;

const Vector3d& CoverageTerm::Nearest(const Vector3d& p) const {
  return targets_[static_cast<std::size_t>(tree_->Nearest(p, -1))];
}

void CoverageTerm::Refresh(const FitVector& x) {
  const FitFrame frame(x);
  active_.clear();
  share_.clear();
  double total = 0.0;
  for (std::size_t j = 0; j < directions_.size(); ++j) {
    const Vector3d& u = directions_[j];
    const Vector3d p = CoverageSample(frame, u, nullptr);
    const Vector3d x_obj = frame.rotation.transpose() * (p - frame.center);
    const Vector3d normal = frame.rotation * SurfaceNormal(frame.size, frame.epsilon, x_obj);
    const Vector3d to_camera = camera_ - p;
    const double facing = normal.dot(to_camera) / (normal.norm() * to_camera.norm());
    if (!(facing > min_facing_)) continue;
    // The cell's area: the cross product of its two spans on the surface.
    const Vector3d s0 = CoverageSample(frame, u + tangents_[j].col(0), nullptr) -
                        CoverageSample(frame, u - tangents_[j].col(0), nullptr);
    const Vector3d s1 = CoverageSample(frame, u + tangents_[j].col(1), nullptr) -
                        CoverageSample(frame, u - tangents_[j].col(1), nullptr);
    const double area = s0.cross(s1).norm();
    if (!(area > 0.0) || !std::isfinite(area)) continue;
    active_.push_back(static_cast<int>(j));
    share_.push_back(area * facing);
    total += area * facing;
  }
  for (double& s : share_) s *= weight_ / total;
}

double CoverageTerm::Evaluate(const FitFrame& frame, Eigen::Index row0, Eigen::VectorXd* residuals,
                              FitJacobian* jacobian) const {
  double sum = 0.0;
  FitJacobianRow row;
  for (std::size_t k = 0; k < active_.size(); ++k) {
    const Vector3d& u = directions_[static_cast<std::size_t>(active_[k])];
    CoverageJacobian dx;
    const Vector3d x = CoverageSample(frame, u, jacobian != nullptr ? &dx : nullptr);
    const double r = SampleResidual(x, &dx, Nearest(x), dead_zone_, cap_, share_[k], jacobian != nullptr ? &row : nullptr);
    const double value = std::isfinite(r) ? r : 0.0;
    sum += value * value;
    const Eigen::Index i = row0 + static_cast<Eigen::Index>(k);
    if (residuals != nullptr) (*residuals)[i] = value;
    if (jacobian != nullptr) {
      if (!row.allFinite()) row.setZero();
      jacobian->row(i) = row;
    }
  }
  return sum;
}

}  // namespace sq::internal
