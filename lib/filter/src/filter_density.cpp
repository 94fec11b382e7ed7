// Steps 4 and 5: the paper's density filter and statistical outlier removal.
#include <pcl/filters/radius_outlier_removal.h>
#include <pcl/filters/statistical_outlier_removal.h>

#include "filter_pcl.h"
#include "sq/filter/filter.h"

namespace sq {

// method.md section 3: the research code keeps a point when a radius search returns at least k+1
// points (itself included). pcl::RadiusOutlierRemoval's "min neighbours" excludes the query point,
// so min_neighbours = k is the same rule. (FLANN's L2 radius in the research code is squared; here
// the radius is a plain distance in metres.)
std::vector<std::size_t> DensityFilterIndices(const PointCloud& cloud, double radius_m, int min_neighbours) {
  if (cloud.empty()) return {};
  if (min_neighbours <= 0) return FiniteIndices(cloud);
  pcl::RadiusOutlierRemoval<pcl::PointXYZ> density;
  density.setInputCloud(filter_internal::ToPclXyz(cloud));
  density.setRadiusSearch(radius_m);
  density.setMinNeighborsInRadius(min_neighbours);
  pcl::Indices kept;
  density.filter(kept);
  return filter_internal::SortedIndices(kept);
}

// The mean distance d_i from each point to its k nearest neighbours is compared with the cloud's
// statistics: p_i is an outlier when d_i > mean(d) + stddev_mul * stddev(d).
std::vector<std::size_t> StatisticalOutlierIndices(const PointCloud& cloud, int mean_k, double stddev_mul) {
  if (mean_k <= 0 || cloud.size() < 3) return FiniteIndices(cloud);
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
  sor.setInputCloud(filter_internal::ToPclXyz(cloud));
  sor.setMeanK(std::min<int>(mean_k, static_cast<int>(cloud.size()) - 1));
  sor.setStddevMulThresh(stddev_mul);
  pcl::Indices kept;
  sor.filter(kept);
  return filter_internal::SortedIndices(kept);
}

}  // namespace sq
