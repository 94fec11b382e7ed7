// Outlier clusters (FitOptions::sparse.min_component_share): a single view of one object is one
// connected surface sample, so the points are linked to their k nearest neighbours that lie within
// the sparse-rejection threshold (factor x the median distance to the k-th nearest neighbour), and
// every connected component with less than a share of the points is dropped. Sparse outliers are
// such components of one point; a small blob of outliers (a few dense points away from the object,
// as stray returns or a neighbouring object's fragment give) is another, and is dense enough to
// pass the sparse test alone.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

#include "fit_grid.h"
#include "fit_problem.h"

namespace sq::internal {
namespace {

int Root(std::vector<int>& parent, int i) {
  while (parent[static_cast<std::size_t>(i)] != i) {
    parent[static_cast<std::size_t>(i)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    i = parent[static_cast<std::size_t>(i)];
  }
  return i;
}

}  // namespace

std::vector<bool> OutlierPoints(const std::vector<Vector3d>& points, int k, double factor, double min_share) {
  const std::size_t n = points.size();
  std::vector<bool> drop(n, false);
  if (k < 1 || n <= static_cast<std::size_t>(k) + 1) return drop;
  PointGrid grid;
  grid.Build(points);
  std::vector<std::vector<std::pair<double, int>>> nearest(n);
  std::vector<double> kth(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    grid.KNearest(points[i], k, static_cast<int>(i), &nearest[i]);
    if (static_cast<int>(nearest[i].size()) == k) kth[i] = std::sqrt(nearest[i].back().first);
  }
  std::vector<double> sorted = kth;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(n / 2), sorted.end());
  const double threshold = factor * sorted[n / 2];
  for (std::size_t i = 0; i < n; ++i) drop[i] = kth[i] > threshold;
  if (!(min_share > 0.0)) return drop;
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  const double threshold2 = threshold * threshold;
  for (std::size_t i = 0; i < n; ++i) {
    if (drop[i]) continue;
    for (const auto& [d2, j] : nearest[i]) {
      if (d2 > threshold2 || drop[static_cast<std::size_t>(j)]) continue;
      const int a = Root(parent, static_cast<int>(i)), b = Root(parent, j);
      if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    }
  }
  std::vector<std::size_t> size(n, 0);
  for (std::size_t i = 0; i < n; ++i)
    if (!drop[i]) ++size[static_cast<std::size_t>(Root(parent, static_cast<int>(i)))];
  const double min_size = min_share * static_cast<double>(n);
  for (std::size_t i = 0; i < n; ++i)
    if (!drop[i] && static_cast<double>(size[static_cast<std::size_t>(Root(parent, static_cast<int>(i)))]) < min_size)
      drop[i] = true;
  return drop;
}

}  // namespace sq::internal
