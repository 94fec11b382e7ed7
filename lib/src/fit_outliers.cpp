// Sparse-point rejection before the fit: uniform outliers around an object are far sparser than
// the sampled surface, so their distance to the k-th nearest neighbour is several times the
// median one. PCL's kd-tree does the neighbour search.
#include <algorithm>

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

#include "fit_problem.h"

namespace sq::internal {

std::vector<bool> SparsePoints(const std::vector<Vector3d>& points, int k, double factor) {
  std::vector<bool> sparse(points.size(), false);
  if (k < 1 || points.size() <= static_cast<std::size_t>(k) + 1) return sparse;
  // Centre before the float conversion so that clouds far from the origin keep their precision.
  const Vector3d origin = points.front();
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->reserve(points.size());
  for (const Vector3d& p : points) {
    const Eigen::Vector3f q = (p - origin).cast<float>();
    cloud->push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
  }
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);
  std::vector<int> index(k + 1);
  std::vector<float> sq_dist(k + 1);
  std::vector<double> kth(points.size(), 0.0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    // k + 1 neighbours: the point itself comes first.
    if (tree.nearestKSearch(cloud->points[i], k + 1, index, sq_dist) == k + 1) kth[i] = std::sqrt(sq_dist[k]);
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
