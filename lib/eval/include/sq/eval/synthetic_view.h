// Synthetic single-view clouds of a posed superquadric with known truth: only the surface facing
// a virtual camera, with optional Gaussian noise and uniform outliers. The basis of the accuracy
// tests and benchmarks (a superquadric with exponents in (0, 2] is convex, so "facing the camera"
// is exactly "visible").
#pragma once

#include <cstdint>
#include <vector>

#include "sq/core/cloud.h"
#include "sq/core/superquadric.h"
#include "sq/eval/raycast.h"
#include "sq/eval/true_shape.h"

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

// How MakeProjectedView images the surface.
struct ProjectedViewOptions {
  // The camera looks at this point (world frame) with image "up" near `up`.
  Vector3d target = Vector3d::Zero();
  Vector3d up = Vector3d::UnitZ();
  // First resolution: the focal length makes the surface's bounding sphere about `target` span this
  // radius in pixels (the image is just large enough to hold it), >= 1.
  int radius_px = 40;
  // The lowest of the resolutions radius_px x 2^k, k <= `max_doublings`, whose image has at least
  // this many hits per point wanted (the largest if none has), so that drawing the points from the
  // hits is close to uniform per pixel. The first one cast is predicted from the mesh's projected
  // area; a higher one is cast only when that falls short.
  double min_hits_per_point = 3.0;
  int max_doublings = 3;
};

// Every pixel's hit of the camera at `camera_position` on `truth`'s surface, world frame: exact ray
// casting of truth.surface() (real self-occlusion). A superquadric's hits are then moved along
// their ray onto its exact surface (bisection on the inside-outside function; a pixel whose ray
// misses the exact surface within 5 mm of the mesh hit is dropped). `camera` (optional) receives
// the camera of the last resolution.
std::vector<Vector3d> ProjectedSurfaceHits(const TrueShape& truth, const Vector3d& camera_position,
                                           std::size_t min_hits, const ProjectedViewOptions& projection,
                                           PinholeCamera* camera = nullptr);

// A view as a depth sensor samples it: options.num_points (minus the outliers) points drawn
// uniformly from ProjectedSurfaceHits (without replacement when there are enough hits), so the
// density per area falls with the cosine of the incidence angle and with depth, followed by the
// same noise and outliers as MakePartialView. Empty cloud when nothing is hit.
PartialView MakeProjectedView(const TrueShape& truth, const PartialViewOptions& options,
                              const ProjectedViewOptions& projection);

// The same from hits computed once (ProjectedSurfaceHits with at least the inliers wanted):
// options.camera_position is not used; outliers go around `fallback_center` when there are no hits.
PartialView MakeProjectedView(const std::vector<Vector3d>& hits, const PartialViewOptions& options,
                              const Vector3d& fallback_center);

}  // namespace sq
