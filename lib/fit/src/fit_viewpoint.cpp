// The viewing side of a single view from its points alone (FitOptions::coverage.estimate): a
// single view of a convex object is a cap that faces its sensor, so
//   - the cap bulges towards the sensor: the quadric height field z = f(x, y) fitted over the
//     points' plane of largest spread (the principal axes, z the least) curves away from the
//     sensor (a peak, f's Hessian trace < 0, when the sensor is on +z);
//   - every point's outward normal faces the sensor: the points' local normals (the least
//     principal axis of each point's nearest neighbours), turned outwards, lie in a cone around the
//     direction towards it.
// The direction is the centre of that cone (the widest margin over the normals); the side is the
// curvature's. A flat patch (a box face seen
// head-on) has no curvature, and no single view tells its sides apart: the sign is then a guess
// (ViewEstimate::curvature near 0).
#include <algorithm>
#include <cmath>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "fit_grid.h"
#include "fit_problem.h"

namespace sq::internal {
namespace {

// Neighbours of a point's local normal.
constexpr int kNormalNeighbours = 10;

// The quadric height field z = a x^2 + b x y + c y^2 + d x + e y + f over the points (x, y, z
// in their principal frame), weighted by Cauchy weights of the residuals in 3 rounds (outliers
// left by the sparse rejection do not bend it); returns a + c, half the Hessian's trace.
double HeightFieldCurvature(const std::vector<Vector3d>& q) {
  const std::size_t n = q.size();
  std::vector<double> w(n, 1.0), r(n, 0.0);
  Eigen::Matrix<double, 6, 1> coef = Eigen::Matrix<double, 6, 1>::Zero();
  for (int round = 0; round < 3; ++round) {
    Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> atb = Eigen::Matrix<double, 6, 1>::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      const double x = q[i].x(), y = q[i].y();
      Eigen::Matrix<double, 6, 1> a;
      a << x * x, x * y, y * y, x, y, 1.0;
      ata += w[i] * a * a.transpose();
      atb += w[i] * a * q[i].z();
    }
    coef = ata.ldlt().solve(atb);
    if (!coef.allFinite()) return 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double x = q[i].x(), y = q[i].y();
      r[i] = std::abs(q[i].z() - (coef[0] * x * x + coef[1] * x * y + coef[2] * y * y + coef[3] * x + coef[4] * y +
                                  coef[5]));
    }
    std::vector<double> sorted = r;
    std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
    const double s = std::max(2.0 * 1.4826 * sorted[n / 2], 1e-9);
    for (std::size_t i = 0; i < n; ++i) w[i] = 1.0 / (1.0 + (r[i] / s) * (r[i] / s));
  }
  return coef[0] + coef[2];
}

// The direction d that maximises the 10 % quantile of n_i . d over the oriented normals, searched
// on a Fibonacci set of `count` directions within `cone` radians of `axis`.
Vector3d WidestMarginDirection(const std::vector<Vector3d>& normals, const Vector3d& axis, double cone, int count,
                               double* margin) {
  const Vector3d a = axis.normalized();
  const Vector3d u = a.unitOrthogonal(), w = a.cross(u);
  std::vector<double> dots(normals.size());
  Vector3d best = a;
  double best_margin = -2.0;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < count; ++k) {
    // Uniform in solid angle within the cone: cos(theta) uniform in [cos(cone), 1].
    const double c = 1.0 - (1.0 - std::cos(cone)) * (k + 0.5) / count;
    const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
    const double phi = golden * k;
    const Vector3d d = c * a + s * (std::cos(phi) * u + std::sin(phi) * w);
    // The q-th smallest dot exceeds the best margin so far only when at most q dots lie at or
    // below it: a count screens out most directions before the selection, and stops as soon as
    // q + 1 do (the same choice; the selections were a sixth of a fit without a camera, perf).
    const std::size_t q = dots.size() / 10;
    std::size_t at_or_below = 0;
    for (std::size_t i = 0; i < normals.size() && at_or_below <= q; ++i) {
      dots[i] = normals[i].dot(d);
      at_or_below += dots[i] <= best_margin ? 1 : 0;
    }
    if (at_or_below > q) continue;
    std::nth_element(dots.begin(), dots.begin() + static_cast<std::ptrdiff_t>(q), dots.end());
    if (dots[q] > best_margin) {
      best_margin = dots[q];
      best = d;
    }
  }
  *margin = best_margin;
  return best;
}

}  // namespace

ViewEstimate EstimateViewDirection(const std::vector<Vector3d>& q) {
  ViewEstimate out;
  out.curvature = HeightFieldCurvature(q);
  const Vector3d side(0.0, 0.0, out.curvature <= 0.0 ? 1.0 : -1.0);
  out.direction = side;
  if (q.size() <= static_cast<std::size_t>(kNormalNeighbours)) return out;
  PointGrid grid;
  grid.Build(q);
  std::vector<std::pair<double, int>> nearest;
  // Outward normals: a convex body's outward normal at p points away from any interior point c,
  // n . (p - c) > 0; c is taken half the largest half-extent behind the centroid, away from the
  // sensor's side.
  const Vector3d inside = -0.5 * side;
  std::vector<Vector3d> normals;
  normals.reserve(q.size());
  for (std::size_t i = 0; i < q.size(); ++i) {
    grid.KNearest(q[i], kNormalNeighbours, -1, &nearest);
    Vector3d mean = Vector3d::Zero();
    for (const auto& [d2, j] : nearest) mean += q[static_cast<std::size_t>(j)];
    mean /= static_cast<double>(nearest.size());
    Matrix3d cov = Matrix3d::Zero();
    for (const auto& [d2, j] : nearest) {
      const Vector3d d = q[static_cast<std::size_t>(j)] - mean;
      cov += d * d.transpose();
    }
    // Closed form, as the denoising's local fits (1 % fewer instructions for a 1,000-point fit
    // without a camera than the iterative solver, callgrind).
    Eigen::SelfAdjointEigenSolver<Matrix3d> eig;
    eig.computeDirect(cov);
    const Vector3d normal = eig.eigenvectors().col(0);
    if (!normal.allFinite()) continue;
    normals.push_back(normal.dot(q[i] - inside) >= 0.0 ? normal : Vector3d(-normal));
  }
  if (normals.size() < 10) return out;
  // Every visible normal faces the sensor: the direction with the widest margin over them (the
  // centre of their cone), coarse over the hemisphere, then fine around the coarse best.
  double margin = 0.0;
  const Vector3d coarse = WidestMarginDirection(normals, side, 0.5 * M_PI, 256, &margin);
  out.direction = WidestMarginDirection(normals, coarse, 12.0 * M_PI / 180.0, 64, &margin);
  out.margin = margin;
  return out;
}

}  // namespace sq::internal
