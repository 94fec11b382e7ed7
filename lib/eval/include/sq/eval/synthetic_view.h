// Synthetic single-view clouds of a posed superquadric with known truth: only the surface facing
// a virtual camera, with optional Gaussian noise and uniform outliers. The basis of the accuracy
// tests and benchmarks (a superquadric with exponents in (0, 2] is convex, so "facing the camera"
// is exactly "visible").
#pragma once

#include <cstdint>
#include <vector>

#include "sq/core/cloud.h"
#include "sq/core/superquadric.h"

namespace sq {

struct PartialViewOptions {
  // Camera centre in the world frame [m]; it looks at the superquadric's centre.
  Vector3d camera_position = Vector3d(0.0, 0.0, -0.4);
  // Points in the returned cloud, outliers included (>= 1).
  std::size_t num_points = 1000;
  // Standard deviation of isotropic Gaussian noise added to surface points [m], >= 0.
  double noise_sigma_m = 0.0;
  // Share of the points replaced by outliers, in [0, 1).
  double outlier_fraction = 0.0;
  // Outliers are uniform in the axis-aligned box around the visible points, grown by this share of
  // the box's largest side on every side (>= 0).
  double outlier_margin = 0.25;
  std::uint64_t seed = 1;
};

struct PartialView {
  PointCloud cloud;              // world frame
  std::vector<bool> is_outlier;  // per point
};

// Visible surface points are drawn uniformly by area over the part of the surface whose outward
// normal faces the camera.
PartialView MakePartialView(const Superquadric& truth, const PartialViewOptions& options);

}  // namespace sq
