// Denoising before the fit: moving-least-squares projection of every point onto a quadric height
// field fitted to its k nearest neighbours (Levin's MLS, as PCL's MovingLeastSquares with
// polynomial order 2), gated by the noise level those same local fits measure.
//
// Why it helps (docs/results.md, the accuracy tables at 2 mm noise): with 2 mm noise on a 3-12 cm object seen from one side, the
// global fit's cost has its minimum centimetres away in the hidden depth even when started from
// the truth (fits started from the true shape drift as far). The local fits average each point with about 30 neighbours
// under the prior that the surface is smooth at that scale, which cuts the noise about threefold
// (radial error median 1.8 -> 0.7 mm on a noisy cylinder) before the superquadric sees it.
//
// Written here rather than with pcl::MovingLeastSquares: PCL's takes a fixed search radius
// (the right one depends on the density, which varies tenfold between the views this fit gets),
// its kd-tree queries cost about 4 us each (fit_outliers.cpp), and it exposes no residuals from
// which to measure the noise that decides whether to smooth at all. The exact k-nearest grid of
// fit_grid.h answers the queries; each local fit is a 3x3 eigenproblem and a 6x6 least squares.
#include <algorithm>
#include <cmath>
#include <utility>

#include <Eigen/Eigenvalues>

#include "fit_grid.h"
#include "fit_problem.h"

namespace sq::internal {
namespace {

// Neighbours of the leave-one-out fits that measure the noise, and about how many points they
// are measured at (see DenoisePoints).
constexpr int kGateNeighbours = 12;
constexpr std::size_t kGatePoints = 250;
// Nearest not-yet-moved neighbours that each local quadric also projects (see DenoisePoints).
constexpr int kShared = 2;

// h(u, v) = c0 + c1 u + c2 v + c3 u^2 + c4 u v + c5 v^2 over the tangent frame (e1, e2) of the
// neighbours' weighted centroid, n = the direction of least spread (local PCA); u, v and h in
// units of the neighbourhood's radius r, so that the fit does not depend on the cloud's units.
struct LocalQuadric {
  Vector3d centroid, e1, e2, normal;
  double radius = 1.0;
  Eigen::Matrix<double, 6, 1> coefficients;

  static Eigen::Matrix<double, 6, 1> Monomials(double u, double v) {
    Eigen::Matrix<double, 6, 1> f;
    f << 1.0, u, v, u * u, u * v, v * v;
    return f;
  }
  // The point moved along the normal onto the height field, at its own tangent coordinates.
  Vector3d Project(const Vector3d& p, double* residual) const {
    const Vector3d d = p - centroid;
    const double u = d.dot(e1), v = d.dot(e2);
    const double h = radius * coefficients.dot(Monomials(u / radius, v / radius));
    *residual = d.dot(normal) - h;
    return centroid + u * e1 + v * e2 + h * normal;
  }
};

// Weighted least squares with Gaussian weights exp(-d^2 / d_k^2), d_k the k-th neighbour's
// distance (Levin's MLS weight with the neighbourhood as its scale).
LocalQuadric FitLocalQuadric(const std::vector<Vector3d>& points, const std::vector<std::pair<double, int>>& nearest) {
  const double h2 = std::max(nearest.back().first, 1e-300);
  std::vector<double> w(nearest.size());
  LocalQuadric L;
  L.centroid.setZero();
  double w_sum = 0.0;
  for (std::size_t j = 0; j < nearest.size(); ++j) {
    w[j] = std::exp(-nearest[j].first / h2);
    L.centroid += w[j] * points[static_cast<std::size_t>(nearest[j].second)];
    w_sum += w[j];
  }
  L.centroid /= w_sum;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (std::size_t j = 0; j < nearest.size(); ++j) {
    const Vector3d d = points[static_cast<std::size_t>(nearest[j].second)] - L.centroid;
    covariance += w[j] * d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen;
  eigen.computeDirect(covariance);  // closed form, ascending eigenvalues
  L.normal = eigen.eigenvectors().col(0);
  L.e2 = eigen.eigenvectors().col(1);
  L.e1 = eigen.eigenvectors().col(2);
  L.radius = std::sqrt(h2);
  Eigen::Matrix<double, 6, 6> normal_matrix = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
  for (std::size_t j = 0; j < nearest.size(); ++j) {
    const Vector3d d = (points[static_cast<std::size_t>(nearest[j].second)] - L.centroid) / L.radius;
    const Eigen::Matrix<double, 6, 1> f = LocalQuadric::Monomials(d.dot(L.e1), d.dot(L.e2));
    const Eigen::Matrix<double, 6, 1> wf = w[j] * f;
    // The lower triangle only, the one the LDLT reads, with the full outer product's roundings
    // (3 % fewer instructions for the denoising, callgrind).
    for (int c = 0; c < 6; ++c) {
      const double wc = w[j] * f[c];
      for (int r = c; r < 6; ++r) normal_matrix(r, c) += wc * f[r];
    }
    rhs += wf * d.dot(L.normal);
  }
  // A tiny ridge keeps a degenerate neighbourhood (points on a line) solvable.
  normal_matrix.diagonal().array() += 1e-12 * normal_matrix.trace();
  L.coefficients = normal_matrix.ldlt().solve(rhs);
  return L;
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

DenoisedPoints DenoisePoints(const std::vector<Vector3d>& points, int k, double min_noise_ratio) {
  DenoisedPoints out;
  if (k < 6 || points.size() <= static_cast<std::size_t>(std::max(k, kGateNeighbours))) return out;
  PointGrid grid;
  grid.Build(points);
  std::vector<std::pair<double, int>> nearest;
  // The noise level: each point against the quadric of its kGateNeighbours nearest others
  // (leave-one-out, so the point cannot pull its own fit), sigma = 1.4826 x the median absolute
  // residual. A small neighbourhood keeps the model error out of it: at k = 30 clean boxes with
  // few points measured up to 0.4 x the spacing (their neighbourhoods straddle edges), at 12
  // they measure at most 0.18, while 2 mm noise on 1,000-point views measures 0.6-1.1
  // (2.0-2.6 mm: it reads 0-30 % high; tests/parts_test.cpp, fit_accuracy_bench tune seeds).
  // Measured on every n-th point, about kGatePoints of them: a median needs no more.
  const std::size_t stride = std::max<std::size_t>(1, points.size() / kGatePoints);
  std::vector<double> residual, spacing;
  for (std::size_t i = 0; i < points.size(); i += stride) {
    grid.KNearest(points[i], kGateNeighbours, static_cast<int>(i), &nearest);
    spacing.push_back(std::sqrt(nearest.front().first));
    double r = 0.0;
    FitLocalQuadric(points, nearest).Project(points[i], &r);
    residual.push_back(std::abs(r));
  }
  out.noise_sigma = 1.4826 * Median(residual);
  out.spacing = Median(spacing);
  if (!(out.noise_sigma > min_noise_ratio * out.spacing)) return out;
  // The projection: each point onto the quadric of its k nearest (itself included). That quadric
  // also moves the point's kShared nearest neighbours not yet moved, which sit where its weights
  // are near 1: a third of the local fits (the whole step 5.0 -> 2.5 ms on a noisy 1,000-point
  // view) and on the tune seeds the same accuracy (2 mm noise 1.48 / 2.98 -> 1.54 / 2.95 mm; 4
  // shared: 1.65 / 3.12).
  out.points = points;
  std::vector<bool> moved(points.size(), false);
  double unused = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (moved[i]) continue;
    grid.KNearest(points[i], k, -1, &nearest);
    const LocalQuadric quadric = FitLocalQuadric(points, nearest);
    // The point itself first: exact duplicates tie with it at distance 0 and may come before it.
    out.points[i] = quadric.Project(points[i], &unused);
    moved[i] = true;
    int shared = 0;
    for (std::size_t j = 0; j < nearest.size() && shared < kShared; ++j) {
      const auto m = static_cast<std::size_t>(nearest[j].second);
      if (moved[m]) continue;
      out.points[m] = quadric.Project(points[m], &unused);
      moved[m] = true;
      ++shared;
    }
  }
  out.applied = true;
  return out;
}

}  // namespace sq::internal
