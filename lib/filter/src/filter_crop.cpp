// Steps 1 and 2 of the chain: drop non-finite points, keep an axis-aligned box (pcl::CropBox).
#include <pcl/filters/crop_box.h>

#include "filter_pcl.h"
#include "sq/filter/filter.h"

namespace sq {

std::vector<std::size_t> FiniteIndices(const PointCloud& cloud) {
  std::vector<std::size_t> keep;
  keep.reserve(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i)
    if (cloud.points[i].allFinite()) keep.push_back(i);
  return keep;
}

std::vector<std::size_t> CropBoxIndices(const PointCloud& cloud, const Eigen::Vector3d& min,
                                        const Eigen::Vector3d& max) {
  if (cloud.empty()) return {};
  pcl::CropBox<pcl::PointXYZ> crop;
  crop.setInputCloud(filter_internal::ToPclXyz(cloud));
  // PCL compares in float; infinite bounds stay infinite.
  crop.setMin(Eigen::Vector4f(min.x(), min.y(), min.z(), 1.0f));
  crop.setMax(Eigen::Vector4f(max.x(), max.y(), max.z(), 1.0f));
  pcl::Indices kept;
  crop.filter(kept);
  return filter_internal::SortedIndices(kept);
}

}  // namespace sq
