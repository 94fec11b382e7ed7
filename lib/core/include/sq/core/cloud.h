// PointCloud: the library's point cloud, with colour and any extra per-point fields carried along
// so that filters keep them.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace sq {

struct PointCloud {
  // Coordinates [m] in the frame named by `frame` (free text, e.g. "camera_optical", "root").
  std::vector<Eigen::Vector3d> points;
  // Packed 0x00RRGGBB per point, or empty when the source had no colour.
  std::vector<std::uint32_t> rgb;
  // Extra scalar fields (normals, intensity, ...): names, and a row-major points x names table.
  std::vector<std::string> extra_names;
  std::vector<float> extra;
  // Organized clouds (stereo, depth cameras) keep width x height = points.size() and may hold
  // non-finite points; unorganized clouds have height 1.
  std::uint32_t width = 0;
  std::uint32_t height = 1;
  std::string frame;
  // Where the sensor was, in the cloud's frame and units: the translation of a PCD file's
  // VIEWPOINT line when the file has one (written back by the PCD writer; other formats have
  // none). Nothing uses it implicitly: `sq-fit --viewpoint pcd` passes it to the fit.
  std::optional<Eigen::Vector3d> sensor_origin;

  std::size_t size() const { return points.size(); }
  bool empty() const { return points.empty(); }
  bool has_rgb() const { return !rgb.empty(); }
  bool organized() const { return height > 1; }

  // The points at `indices`, in that order, with their colour and extra fields; unorganized.
  PointCloud Select(const std::vector<std::size_t>& indices) const;
  // Drops non-finite points (the result is unorganized) and returns how many were dropped.
  std::size_t DropNonFinite();
  // Appends the points of `other`; colour and extra fields survive only when both clouds have them.
  void Append(const PointCloud& other);
};

// Centroid of the finite points (zero for an empty cloud).
Eigen::Vector3d Centroid(const PointCloud& cloud);

}  // namespace sq
