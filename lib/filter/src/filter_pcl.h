// Private to the filter steps: the bridge from sq::PointCloud to PCL's point type. PCL headers are
// heavy, so they stay in the filter_*.cpp files and this header; the public filter.h has none.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "sq/core/cloud.h"

namespace sq::filter_internal {

// Coordinates only (float, as PCL's algorithms use), in the same order; not organized.
inline pcl::PointCloud<pcl::PointXYZ>::Ptr ToPclXyz(const PointCloud& cloud) {
  auto out = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  out->resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud.points[i];
    (*out)[i] = pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  }
  out->width = static_cast<std::uint32_t>(cloud.size());
  out->height = 1;
  // Dense tells PCL there is no non-finite point to skip, which lets RadiusOutlierRemoval use a
  // k-nearest search capped at k instead of listing every neighbour in the radius.
  out->is_dense = true;
  for (const auto& p : cloud.points) out->is_dense = out->is_dense && p.allFinite();
  return out;
}

// PCL's index list to ours, sorted ascending (the steps keep the input order).
template <typename PclIndices>
std::vector<std::size_t> SortedIndices(const PclIndices& in) {
  std::vector<std::size_t> out(in.begin(), in.end());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace sq::filter_internal
