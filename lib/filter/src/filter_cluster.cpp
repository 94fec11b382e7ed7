// Steps 7 and 8: Euclidean clusters (pcl::EuclideanClusterExtraction) and the choice of the object.
#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include <Eigen/Geometry>

#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include "filter_pcl.h"
#include "sq/filter/filter.h"

namespace sq {

std::vector<std::vector<std::size_t>> EuclideanClusters(const PointCloud& cloud, double tolerance_m,
                                                        std::size_t min_points, std::size_t max_points) {
  if (cloud.empty()) return {};
  auto pcl_cloud = filter_internal::ToPclXyz(cloud);
  auto tree = pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  tree->setInputCloud(pcl_cloud);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> extraction;
  extraction.setInputCloud(pcl_cloud);
  extraction.setSearchMethod(tree);
  extraction.setClusterTolerance(tolerance_m);
  extraction.setMinClusterSize(static_cast<pcl::uindex_t>(std::min<std::size_t>(min_points, std::numeric_limits<pcl::uindex_t>::max())));
  extraction.setMaxClusterSize(static_cast<pcl::uindex_t>(std::min<std::size_t>(max_points, std::numeric_limits<pcl::uindex_t>::max())));
  std::vector<pcl::PointIndices> found;
  extraction.extract(found);

  std::vector<std::vector<std::size_t>> clusters;
  clusters.reserve(found.size());
  for (const auto& f : found) clusters.push_back(filter_internal::SortedIndices(f.indices));
  // Largest first; equal sizes by first point, so the order never depends on PCL's sort.
  std::sort(clusters.begin(), clusters.end(), [](const auto& a, const auto& b) {
    return a.size() != b.size() ? a.size() > b.size() : a.front() < b.front();
  });
  return clusters;
}

bool StandsOn(const PointCloud& cluster, const Plane& plane, double band_m) {
  if (cluster.empty()) return false;
  double low = std::numeric_limits<double>::infinity();
  Eigen::Vector3d lo = cluster.points.front(), hi = lo;
  for (const auto& p : cluster.points) {
    low = std::min(low, plane.SignedDistance(p));
    lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  }
  return low <= band_m + 0.02 && (hi - lo).maxCoeff() <= 0.5;
}

void OrderStandingFirst(const Plane& plane, double band_m, std::vector<PointCloud>* clusters) {
  std::vector<std::pair<bool, std::size_t>> key(clusters->size());
  for (std::size_t k = 0; k < clusters->size(); ++k) key[k] = {!StandsOn((*clusters)[k], plane, band_m), k};
  std::stable_sort(key.begin(), key.end());
  std::vector<PointCloud> out;
  out.reserve(clusters->size());
  for (const auto& [unused, k] : key) out.push_back(std::move((*clusters)[k]));
  *clusters = std::move(out);
}

std::size_t GiveBackBottom(const PointCloud& band, const Plane& plane, double cell_m, std::vector<PointCloud>* clusters) {
  if (band.empty() || clusters->empty()) return 0;
  const Eigen::Vector3d u = plane.normal.unitOrthogonal(), v = plane.normal.cross(u);
  auto cell = [&](const Eigen::Vector3d& p) {
    return std::make_pair(static_cast<long long>(std::floor(u.dot(p) / cell_m)),
                          static_cast<long long>(std::floor(v.dot(p) / cell_m)));
  };
  struct PairHash {
    std::size_t operator()(const std::pair<long long, long long>& c) const {
      return static_cast<std::size_t>(c.first * 73856093LL ^ c.second * 19349663LL);
    }
  };
  // Cell -> the largest cluster (clusters come largest first) with a point of its base over it:
  // within 2 cm of its lowest point, where the object meets the band (not a handle or a lid
  // overhanging the table).
  std::unordered_map<std::pair<long long, long long>, std::size_t, PairHash> owner;
  for (std::size_t k = 0; k < clusters->size(); ++k) {
    double low = std::numeric_limits<double>::infinity();
    for (const auto& p : (*clusters)[k].points) low = std::min(low, plane.SignedDistance(p));
    for (const auto& p : (*clusters)[k].points) {
      if (plane.SignedDistance(p) > low + 0.02) continue;
      const auto c = cell(p);
      for (long long da = -1; da <= 1; ++da)
        for (long long db = -1; db <= 1; ++db) owner.emplace(std::make_pair(c.first + da, c.second + db), k);
    }
  }
  std::vector<std::vector<std::size_t>> given(clusters->size());
  std::size_t total = 0;
  for (std::size_t i = 0; i < band.size(); ++i) {
    auto it = owner.find(cell(band.points[i]));
    if (it == owner.end()) continue;
    given[it->second].push_back(i);
    ++total;
  }
  for (std::size_t k = 0; k < clusters->size(); ++k)
    if (!given[k].empty()) (*clusters)[k].Append(band.Select(given[k]));
  return total;
}

Expected<std::size_t> ChooseCluster(const std::vector<PointCloud>& clusters, const FilterOptions& o) {
  if (clusters.empty()) return Infeasible("choose: no cluster to choose from");
  switch (o.choice) {
    case ClusterChoice::kLargest:
      return std::size_t{0};  // clusters come largest first
    case ClusterChoice::kNearest: {
      std::size_t best = 0;
      double best_d = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k < clusters.size(); ++k) {
        const double d = (Centroid(clusters[k]) - o.near_point).norm();
        if (d < best_d) best_d = d, best = k;
      }
      return best;
    }
    case ClusterChoice::kInBox: {
      std::size_t best = 0, best_count = 0;
      for (std::size_t k = 0; k < clusters.size(); ++k) {
        std::size_t count = 0;
        for (const auto& p : clusters[k].points)
          if ((p.array() >= o.choice_box_min.array()).all() && (p.array() <= o.choice_box_max.array()).all()) ++count;
        if (count > best_count) best_count = count, best = k;
      }
      if (best_count == 0) return Infeasible("choose: no cluster has a point inside the given box");
      return best;
    }
  }
  return Internal("choose: unknown choice");
}

}  // namespace sq
