#include "sq/eval/synthetic_view.h"

#include <algorithm>
#include <random>

namespace sq {

PartialView MakePartialView(const Superquadric& truth, const PartialViewOptions& o) {
  PartialView view;
  const std::size_t n = std::max<std::size_t>(o.num_points, 1);
  const std::size_t outliers = std::min(n - 1, static_cast<std::size_t>(o.outlier_fraction * n + 0.5));
  const std::size_t inliers = n - outliers;
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);

  // Draw surface samples in batches until enough face the camera (about half of them do).
  std::vector<Vector3d> visible;
  std::uint64_t batch_seed = o.seed * 7919 + 1;
  while (visible.size() < inliers) {
    const std::size_t want = 2 * (inliers - visible.size()) + 64;
    for (const Vector3d& p : SampleSurfaceUniform(truth, want, batch_seed++)) {
      const Vector3d normal = truth.rotation * SurfaceNormal(truth.size, truth.epsilon, truth.ObjectFromWorld(p));
      if (normal.dot(o.camera_position - p) > 0.0) visible.push_back(p);
      if (visible.size() == inliers) break;
    }
    if (batch_seed > o.seed * 7919 + 1000) break;  // camera inside the object: nothing is visible
  }
  // Every draw is its own statement, in the order GCC evaluated the original one-expression form
  // (arguments right to left: z first), so the views are the same with every compiler and the
  // figures measured on them stand (C++ leaves the order of draws within one expression open).
  for (Vector3d& p : visible) {
    if (o.noise_sigma_m > 0.0) {
      const double nz = gauss(rng), ny = gauss(rng), nx = gauss(rng);
      p += o.noise_sigma_m * Vector3d(nx, ny, nz);
    }
  }

  Vector3d lo = Vector3d::Constant(1e300), hi = Vector3d::Constant(-1e300);
  for (const Vector3d& p : visible) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (visible.empty()) lo = hi = truth.center;
  const double grow = o.outlier_margin * (hi - lo).maxCoeff();
  lo.array() -= grow;
  hi.array() += grow;
  std::uniform_real_distribution<double> unit(0.0, 1.0);

  view.cloud.points = visible;
  view.is_outlier.assign(visible.size(), false);
  for (std::size_t k = 0; k < outliers; ++k) {
    const double uz = unit(rng), uy = unit(rng), ux = unit(rng);
    view.cloud.points.push_back(lo + Vector3d(ux, uy, uz).cwiseProduct(hi - lo));
    view.is_outlier.push_back(true);
  }
  // Interleave outliers with inliers so that a stride subsample keeps the mixture.
  std::vector<std::size_t> order(view.cloud.points.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  PartialView shuffled;
  shuffled.cloud = view.cloud.Select(order);
  shuffled.is_outlier.reserve(order.size());
  for (std::size_t i : order) shuffled.is_outlier.push_back(view.is_outlier[i]);
  shuffled.cloud.frame = "world";
  return shuffled;
}

}  // namespace sq
