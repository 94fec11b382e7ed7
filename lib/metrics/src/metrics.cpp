#include "sq/metrics/metrics.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "sq/core/superquadric_union.h"

namespace sq {

std::vector<double> NearestNeighbourDistances(const std::vector<Eigen::Vector3d>& reference,
                                              const std::vector<Eigen::Vector3d>& query) {
  std::vector<double> out(query.size(), std::numeric_limits<double>::infinity());
  if (reference.empty() || query.empty()) return out;
  // Centre the coordinates before the float conversion PCL needs, so that clouds far from the
  // origin keep their precision.
  const Eigen::Vector3d origin = reference.front();
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  cloud->reserve(reference.size());
  for (const auto& p : reference) {
    const Eigen::Vector3f q = (p - origin).cast<float>();
    cloud->push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
  }
  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(cloud);
  std::vector<int> index(1);
  std::vector<float> sq_dist(1);
  for (std::size_t i = 0; i < query.size(); ++i) {
    const Eigen::Vector3f q = (query[i] - origin).cast<float>();
    if (tree.nearestKSearch(pcl::PointXYZ(q.x(), q.y(), q.z()), 1, index, sq_dist) == 1)
      out[i] = (reference[index[0]] - query[i]).norm();  // exact distance in double
  }
  return out;
}

ChamferDistance Chamfer(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  ChamferDistance c;
  const auto ab = NearestNeighbourDistances(b, a);
  const auto ba = NearestNeighbourDistances(a, b);
  c.a_to_b_mean = ab.empty() ? 0.0 : std::accumulate(ab.begin(), ab.end(), 0.0) / ab.size();
  c.b_to_a_mean = ba.empty() ? 0.0 : std::accumulate(ba.begin(), ba.end(), 0.0) / ba.size();
  c.symmetric = 0.5 * (c.a_to_b_mean + c.b_to_a_mean);
  return c;
}

ChamferDistance SuperquadricChamfer(const Superquadric& a, const Superquadric& b, std::size_t query_samples,
                                    std::size_t reference_samples, std::uint64_t seed) {
  ChamferDistance c;
  const auto ab = NearestNeighbourDistances(SampleSurfaceUniform(b, reference_samples, seed + 1),
                                            SampleSurfaceUniform(a, query_samples, seed));
  const auto ba = NearestNeighbourDistances(SampleSurfaceUniform(a, reference_samples, seed + 2),
                                            SampleSurfaceUniform(b, query_samples, seed + 3));
  c.a_to_b_mean = std::accumulate(ab.begin(), ab.end(), 0.0) / std::max<std::size_t>(ab.size(), 1);
  c.b_to_a_mean = std::accumulate(ba.begin(), ba.end(), 0.0) / std::max<std::size_t>(ba.size(), 1);
  c.symmetric = 0.5 * (c.a_to_b_mean + c.b_to_a_mean);
  return c;
}

double MeanDistanceToUnion(const std::vector<Superquadric>& parts, const std::vector<Vector3d>& points,
                           std::size_t surface_samples, std::uint64_t seed) {
  if (points.empty()) return 0.0;
  const auto d = NearestNeighbourDistances(SampleUnionSurface(parts, surface_samples, seed), points);
  return std::accumulate(d.begin(), d.end(), 0.0) / static_cast<double>(d.size());
}

}  // namespace sq
