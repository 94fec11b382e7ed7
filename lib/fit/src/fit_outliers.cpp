// Sparse-point rejection before the fit: uniform outliers around an object are far sparser than
// the sampled surface, so their distance to the k-th nearest neighbour is several times the
// median one. The neighbour search is the exact grid of fit_grid.h: with PCL's kd-tree
// (KdTreeFLANN) the 1,000 queries of a default fit took 4-5 ms CPU, as long as the whole
// candidate stage of a clean view (perf, fit_accuracy_bench); the grid takes a fraction of that.
#include "fit_problem.h"

namespace sq::internal {

std::vector<bool> SparsePoints(const std::vector<Vector3d>& points, int k, double factor) {
  return OutlierPoints(points, k, factor, 0.0);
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
