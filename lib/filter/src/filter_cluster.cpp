// Steps 7 and 8: Euclidean clusters (pcl::EuclideanClusterExtraction) and the choice of the object.
#include <algorithm>
#include <limits>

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
