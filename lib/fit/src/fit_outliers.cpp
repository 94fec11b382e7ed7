// Sparse-point rejection before the fit: uniform outliers around an object are far sparser than
// the sampled surface, so their distance to the k-th nearest neighbour is several times the
// median one. The neighbour search is the exact grid of fit_grid.h: with PCL's kd-tree
// (KdTreeFLANN) the 1,000 queries of a default fit took 4-5 ms CPU, as long as the whole
// candidate stage of a clean view (perf, fit_accuracy_bench); the grid takes a fraction of that.
#include <algorithm>
#include <cmath>
#include <utility>

#include "fit_grid.h"
#include "fit_problem.h"

namespace sq::internal {

std::vector<bool> SparsePoints(const std::vector<Vector3d>& points, int k, double factor) {
  std::vector<bool> sparse(points.size(), false);
  if (k < 1 || points.size() <= static_cast<std::size_t>(k) + 1) return sparse;
  PointGrid grid;
  grid.Build(points);
  std::vector<double> kth(points.size(), 0.0);
  std::vector<std::pair<double, int>> nearest;
  for (std::size_t i = 0; i < points.size(); ++i) {
    grid.KNearest(points[i], k, static_cast<int>(i), &nearest);
    if (static_cast<int>(nearest.size()) == k) kth[i] = std::sqrt(nearest.back().first);
  }
  std::vector<double> sorted = kth;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double threshold = factor * sorted[sorted.size() / 2];
  for (std::size_t i = 0; i < points.size(); ++i) sparse[i] = kth[i] > threshold;
  return sparse;
}

std::vector<Vector3d> DenseCore(const std::vector<Vector3d>& points, int k, double factor) {
  const std::vector<bool> sparse = SparsePoints(points, k, factor);
  std::vector<Vector3d> core;
  core.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    if (!sparse[i]) core.push_back(points[i]);
  return core;
}

}  // namespace sq::internal
