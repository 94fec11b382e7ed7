#include "sq/core/cloud.h"

namespace sq {

PointCloud PointCloud::Select(const std::vector<std::size_t>& indices) const {
  PointCloud out;
  out.frame = frame;
  out.sensor_origin = sensor_origin;
  out.extra_names = extra_names;
  const std::size_t k = extra_names.size();
  out.points.reserve(indices.size());
  if (has_rgb()) out.rgb.reserve(indices.size());
  out.extra.reserve(indices.size() * k);
  for (std::size_t i : indices) {
    out.points.push_back(points[i]);
    if (has_rgb()) out.rgb.push_back(rgb[i]);
    for (std::size_t j = 0; j < k; ++j) out.extra.push_back(extra[i * k + j]);
  }
  out.width = static_cast<std::uint32_t>(out.points.size());
  out.height = 1;
  return out;
}

std::size_t PointCloud::DropNonFinite() {
  std::vector<std::size_t> keep;
  keep.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    if (points[i].allFinite()) keep.push_back(i);
  const std::size_t dropped = points.size() - keep.size();
  if (dropped > 0 || organized()) *this = Select(keep);
  return dropped;
}

void PointCloud::Append(const PointCloud& other) {
  const bool keep_rgb = has_rgb() || empty();
  points.insert(points.end(), other.points.begin(), other.points.end());
  if (keep_rgb && other.has_rgb()) {
    rgb.insert(rgb.end(), other.rgb.begin(), other.rgb.end());
  } else {
    rgb.clear();
  }
  if (extra_names == other.extra_names) {
    extra.insert(extra.end(), other.extra.begin(), other.extra.end());
  } else {
    extra_names.clear();
    extra.clear();
  }
  width = static_cast<std::uint32_t>(points.size());
  height = 1;
}

Eigen::Vector3d Centroid(const PointCloud& cloud) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  std::size_t n = 0;
  for (const auto& p : cloud.points)
    if (p.allFinite()) {
      sum += p;
      ++n;
    }
  return n ? Eigen::Vector3d(sum / static_cast<double>(n)) : Eigen::Vector3d::Zero();
}

}  // namespace sq
