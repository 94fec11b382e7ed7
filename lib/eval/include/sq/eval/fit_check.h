// A fit judged against the cloud it was fitted to, without ground truth (`sq-eval check`): how
// much of the cloud lies near the model's surface, whether the model is as long as the cloud along
// the axes the camera saw well, and whether it stands on the support plane.
//
// Definitions (docs/sq-eval.md, `sq-eval check`):
// - Distance: the Euclidean distance from a point to the nearest point of the model's surface,
//   found by a search over the surface (SurfaceDistance below), not the radial approximation the
//   fit minimises (which overstates the distance where the ray from the centre meets the surface
//   obliquely: at a box's faces away from their middle).
// - Visible extent along model axis i: the range of the points' coordinates along that axis
//   between the extent_trim and 1 - extent_trim quantiles (0.5 % of the points left out at each
//   end by default, so that a few stray points do not set it). Model extent: 2 a_i. Ratio: model /
//   visible. The two best-seen axes: the two with the largest visible extent (the third is, for a
//   single view, mostly the depth the camera could not see).
// - Lowest point: the signed height of the model's lowest surface point above the plane (exact,
//   through the superquadric's support function).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sq/core/plane.h"
#include "sq/core/status.h"
#include "sq/core/superquadric.h"

namespace sq {

struct FitCheckOptions {
  double distance_m = 0.005;       // a point is near the surface within this distance (> 0)
  double min_near_share = 0.7;     // plausible: at least this share of the points near the surface
  double min_extent_ratio = 0.85;  // plausible: model / visible extent on both best-seen axes within
  double max_extent_ratio = 1.3;   //   [min_extent_ratio, max_extent_ratio]
  double max_support_gap_m = 0.005;  // plausible, with a plane: |lowest point height| at most this
  double extent_trim = 0.005;      // share of the points left out at each end of an axis, [0, 0.25]
};

struct FitCheck {
  std::size_t points = 0;
  double near_share = 0.0;         // share of the points within distance_m of the surface
  double near_share_radial = 0.0;  // the same with the radial distance (what sq-fit's cost uses)
  double mean_distance_m = 0.0, median_distance_m = 0.0, p90_distance_m = 0.0;
  Vector3d model_extent_m = Vector3d::Zero();    // 2 a_i, along the model's axes
  Vector3d visible_extent_m = Vector3d::Zero();  // of the points, along the model's axes
  Vector3d extent_ratio = Vector3d::Zero();      // model / visible (infinite when visible is 0)
  std::array<int, 2> best_seen_axes{0, 1};       // the two axes of largest visible extent, larger first
  std::optional<double> lowest_point_height_m;   // with a plane
  bool near_ok = false, extent_ok = false;
  std::optional<bool> support_ok;                // with a plane
  bool plausible = false;                        // every rule above that applies holds
  std::vector<std::string> failed;               // the rules that fail, with their measured values
  nlohmann::json ToJson() const;
};

// Ok when the distance is positive and finite, shares in [0, 1], 0 < min ratio <= max ratio, the
// gap non-negative and the trim in [0, 0.25].
Status ValidateFitCheckOptions(const FitCheckOptions& options);

// Judges `model` against `points` (world frame, at least one point, all finite). kInvalidArgument
// for bad options or an invalid model, kInvalidInput for an empty or non-finite cloud.
Expected<FitCheck> CheckFit(const Superquadric& model, const std::vector<Vector3d>& points,
                            const std::optional<Plane>& plane, const FitCheckOptions& options = {});

// The Euclidean distance from a world point to the model's surface, signed: negative inside. The
// nearest surface point is searched over the rays from the centre through the point's octant (the
// surface is symmetric about the object's coordinate planes, so the nearest point lies in that
// octant): on each of the octant's three faces of the bounding box, the best of a 9 x 9 grid of
// rays through it, refined by a pattern search over the ray's angles down to 1e-7 rad (a face
// whose start is two grid cells farther than the best result is skipped); the
// nearest of the three. Every candidate is a surface point, so the magnitude is never below the
// true distance; within 1e-7 m of the exact distance to a sphere, against 400,000 surface samples never
// farther than the nearest sample (tests/fit_check_test.cpp).
double SurfaceDistance(const Superquadric& model, const Vector3d& p_world);

// The signed height of the model's lowest surface point above `plane` (negative below it).
double LowestSurfaceHeight(const Superquadric& model, const Plane& plane);

}  // namespace sq
