// sq-filter's library: from a raw single-view scene cloud to the object's points and the support
// plane (docs/method.md section 3; the paper pre-filters the object's points to "discard regions
// with low density", real scenes also need the table and the other objects removed).
//
// The chain runs in this fixed order; every step is an option and can be switched off:
//   1. finite       drop non-finite points (organized clouds hold NaN pixels)
//   2. crop         keep the points inside an axis-aligned box (pcl::CropBox)
//   3. downsample   one measured point per cubic voxel (pcl::UniformSampling)
//   4. plane        the support plane: RANSAC (pcl::SACSegmentation) proposes several planes, the
//                   one objects stand on is chosen (not a wall, a far floor or an object's face),
//                   its inliers, everything below it and the other candidates larger than an
//                   object (walls) removed; the normal points to the objects.
//                   Object-only clouds have no such plane: the step then passes every point on
//   5. density      the paper's density filter: keep a point when a radius search finds at least
//                   k other points (pcl::RadiusOutlierRemoval)
//   6. outliers     statistical outlier removal (pcl::StatisticalOutlierRemoval)
//   7. cluster      Euclidean cluster extraction (pcl::EuclideanClusterExtraction)
//   8. choose       the object cluster: largest, nearest to a point, or inside a box
// Why this order: cropping and downsampling come first so that the cost of every neighbour search
// is bounded and the density and outlier parameters mean the same thing whatever the sensor's
// resolution (they count voxels, not pixels). The plane comes before the density and outlier
// filters because RANSAC does not need clean input and the table is most of a table-top scene
// (70% of the mug scene's points): the neighbour searches, the costly part, then run on what
// stands on the table only. Every step selects points by index (PointCloud::Select), so colour and
// extra fields survive and no point is invented (a voxel centroid would average the object with
// the background across a depth edge).
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "sq/core/cloud.h"
#include "sq/core/plane.h"
#include "sq/core/status.h"

namespace sq {

// What the plane step does.
enum class PlaneMode {
  kOff,       // no plane detection (object-only clouds such as the iCub reference clouds)
  kOptional,  // remove the support plane when one is found, else go on without one (the reason is
              // in FilterResult::plane_note)
  kRequired,  // no support plane is a failure (kInfeasible)
};

// How the side of the plane where objects stand is decided (when FilterOptions::up is not set).
enum class TableSide {
  kViewpoint,  // the sensor sees the table's top: h(viewpoint) > 0. Right for any cloud in the
               // sensor's frame (viewpoint = origin) or whose viewpoint is given.
  kClusters,   // the side holding more of the points left after the plane is removed, counting
               // only points within cluster_side_band_m of the plane (objects stand on the table,
               // the floor seen past the table's edge is farther away).
};

// How the object cluster is chosen among the clusters.
enum class ClusterChoice {
  kLargest,  // the cluster with the most points
  kNearest,  // the cluster whose centroid is nearest to FilterOptions::near_point
  kInBox,    // the cluster with the most points inside [choice_box_min, choice_box_max]
};

struct FilterOptions {
  // --- 2. crop box. Points outside [crop_min, crop_max] (frame of the input, [m]) are removed.
  // Defaults: unbounded (the step keeps everything). Each coordinate of crop_min <= crop_max.
  Eigen::Vector3d crop_min = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  Eigen::Vector3d crop_max = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());

  // --- 3. downsampling. Side of the cubic voxels [m]; each occupied voxel keeps its measured point
  // nearest to the voxel centre. 0 switches the step off. Range 0 or [1e-4, 1]. Default 5 mm: the
  // PCL mug at 0.8 m keeps ~900 points (plenty for a fit) and that scene's 209,000 points shrink
  // to 33,000, which keeps the neighbour searches of the later steps within the speed budget.
  double voxel_size_m = 0.005;

  // --- 4. support plane.
  PlaneMode plane_mode = PlaneMode::kOptional;
  // RANSAC inlier threshold and removal band [m]: points with |h(p)| <= this are the table.
  // Range (0, 1], default 0.01 m (stereo noise at 1 m is a few mm).
  double plane_distance_m = 0.01;
  // RANSAC iterations, [1, 1e6], default 1000.
  int plane_max_iterations = 1000;
  // A plane counts as a candidate when it holds at least this share of the points reaching the
  // step. Range [0, 1], default 0.1.
  double plane_min_inlier_fraction = 0.1;
  // RANSAC runs up to this many times, each on the points the previous planes left; the support
  // plane is chosen among these candidates. Range [1, 20], default 4 (table, wall, floor, a face).
  int plane_candidates = 4;
  // The object keeps its bottom: after clustering, the plane-band points higher than the table's
  // noise (max(2 mm, 3 x the inliers' RMS distance)) that lie under a cluster's base go back
  // to that cluster. Default true.
  bool plane_keep_bottom = true;
  // Also remove the points below the plane (h(p) < -plane_distance_m): table legs, the floor
  // seen past the table's edge. Default true.
  bool plane_remove_below = true;
  // The expected "up" direction of the support plane's normal, in the input frame (need not be
  // unit). Zero (the default) = any orientation. When set, RANSAC only accepts planes whose normal
  // is within up_max_angle_rad of it, and the normal is oriented along it (so table_side is unused).
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  // Range (0, pi/2], default pi/12 rad (15 degrees).
  double up_max_angle_rad = 0.2617993877991494;
  // Side of the plane where objects stand, when `up` is zero.
  TableSide table_side = TableSide::kViewpoint;
  // The sensor's position in the input frame [m], for TableSide::kViewpoint. Default: origin (a
  // cloud in the camera's frame).
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();
  // For TableSide::kClusters: the band above/below the plane in which points vote [m], (0, 10],
  // default 0.3 m.
  double cluster_side_band_m = 0.3;

  // --- 5. density filter (method.md section 3). A point is kept when at least
  // density_min_neighbours other points lie within density_radius_m of it. 0 neighbours switches
  // the step off. Radius range (0, 1] m, default 0.015 m; neighbours range [0, 10000], default 8.
  // On a surface downsampled at 5 mm a 1.5 cm disc holds ~28 points (~14 at an edge), so 8 keeps
  // every real surface and removes isolated flying pixels and thin stereo streaks. (The research
  // code uses radius 0.005 m and 100 neighbours on raw, not downsampled, iCub object clouds; scale
  // the radius with the voxel size.)
  double density_radius_m = 0.015;
  int density_min_neighbours = 8;

  // --- 6. statistical outlier removal. A point is removed when its mean distance to its
  // outlier_mean_k nearest neighbours exceeds the mean over the cloud by more than
  // outlier_stddev_mul standard deviations. outlier_mean_k 0 switches the step off.
  // Range: mean_k [0, 1000], default 10; stddev_mul (0, 100], default 2.
  int outlier_mean_k = 10;
  double outlier_stddev_mul = 2.0;

  // --- 7. Euclidean clustering. Points closer than cluster_tolerance_m are in one cluster.
  // Switch off with cluster = false (then the object is every point left). Tolerance range
  // (0, 1] m, default 0.01 m = two voxels (it must exceed the voxel size; objects nearer than this
  // merge, a larger value also multiplies the cost of the radius searches).
  bool cluster = true;
  double cluster_tolerance_m = 0.01;
  // Clusters with fewer points are dropped (noise blobs), range [1, ...], default 50.
  std::size_t cluster_min_points = 50;
  // Clusters with more points are dropped (walls), default unbounded.
  std::size_t cluster_max_points = std::numeric_limits<std::size_t>::max();

  // --- 8. choice of the object cluster.
  ClusterChoice choice = ClusterChoice::kLargest;
  // For kNearest: the point [m], input frame.
  Eigen::Vector3d near_point = Eigen::Vector3d::Zero();
  // For kInBox: the box [m], input frame; each coordinate of min <= max.
  Eigen::Vector3d choice_box_min = Eigen::Vector3d::Zero();
  Eigen::Vector3d choice_box_max = Eigen::Vector3d::Zero();

};

// kInvalidArgument naming the first field out of range.
Status ValidateFilterOptions(const FilterOptions& options);

// What one step did.
struct FilterStepReport {
  std::string name;         // "finite", "crop", "downsample", "density", "outliers", "plane", "cluster", "choose"
  bool enabled = false;     // false: switched off by its option (points pass through)
  std::size_t points_in = 0;
  std::size_t points_out = 0;
  double time_ms = 0.0;
  std::size_t removed() const { return points_in - points_out; }
};

// One RANSAC candidate of the plane step and what lies around it (docs/sq-filter.md, "Which plane
// is the table"). Blobs: the points off every candidate plane, above this one by at most 0.5 m,
// joined through 2 cm cells; a blob stands on the plane when its lowest point is within
// plane_distance_m + 2 cm of it and it is near the plane's footprint.
struct PlaneCandidateReport {
  Plane plane;                    // oriented
  std::size_t inliers = 0;
  double noise_m = 0.0;           // RMS distance of the inliers to the plane
  double size_m = 0.0;            // square root of the inliers' footprint area (2 cm cells)
  std::size_t below = 0;          // points behind it (up to 0.5 m) inside its footprint
  std::size_t object_points = 0;  // points of the blobs of object size (<= 0.5 m) standing on it
  double largest_object_m = 0.0;  // the largest blob standing on it (its bounding box's longest side)
  bool support = false;           // passes the rule
  bool chosen = false;
  std::string verdict;            // "support" or why not
};

struct FilterResult {
  // The chosen object's points (every point left when clustering is off), fields kept.
  PointCloud object;
  // Every cluster, largest first (ties: the one whose first point comes first); with a support
  // plane, the clusters standing on it (StandsOn) come first. Empty when clustering is off.
  std::vector<PointCloud> clusters;
  std::size_t chosen = 0;  // index into `clusters`
  // The support plane, oriented (h > 0 where objects stand); absent when the step is off or found
  // nothing (kOptional).
  std::optional<Plane> plane;
  std::size_t plane_inliers = 0;
  // Why no plane was removed when the step is optional and found no support plane (empty when a
  // plane was found or the step is off or required).
  std::string plane_note;
  // The candidate planes and the verdict on each (empty when the step is off).
  std::vector<PlaneCandidateReport> plane_candidates;
  // Plane-band points given back to the chosen object as its bottom.
  std::size_t bottom_points = 0;
  std::vector<FilterStepReport> steps;  // in chain order
  double total_time_ms = 0.0;

  // {"steps": [{name, enabled, points_in, points_out, removed, time_ms}], "total_time_ms",
  //  "plane": [a,b,c,d] | null, "plane_inliers", "plane_note", "plane_candidates": [{plane,
  //  inliers, noise_m, size_m, below, object_points, largest_object_m, support, chosen, verdict}],
  //  "bottom_points", "clusters": [{points, centroid}], "chosen", "object_points"}.
  nlohmann::json ToJson() const;
};

// Runs the whole chain. Errors: kInvalidArgument (options), kInvalidInput (empty input, or a step
// removed every point: the message names the step and its parameters), kInfeasible (no plane when
// required, no cluster, no cluster near the point / in the box).
Expected<FilterResult> FilterScene(const PointCloud& cloud, const FilterOptions& options);

// ---- The steps one by one: each returns the indices (ascending) of the points it keeps in the
// cloud it is given. Non-finite points are never kept.
std::vector<std::size_t> FiniteIndices(const PointCloud& cloud);
std::vector<std::size_t> CropBoxIndices(const PointCloud& cloud, const Eigen::Vector3d& min, const Eigen::Vector3d& max);
// kInvalidArgument when the grid would need more than 2^31 voxels (a huge cloud at a tiny voxel).
Expected<std::vector<std::size_t>> DownsampleIndices(const PointCloud& cloud, double voxel_size_m);
std::vector<std::size_t> DensityFilterIndices(const PointCloud& cloud, double radius_m, int min_neighbours);
std::vector<std::size_t> StatisticalOutlierIndices(const PointCloud& cloud, int mean_k, double stddev_mul);

struct PlaneDetection {
  Plane plane;                       // oriented (see FilterOptions::table_side / up)
  double noise_m = 0.0;              // RMS distance of the plane's inliers
  std::vector<std::size_t> inliers;  // |h| <= plane_distance_m, ascending
  std::vector<std::size_t> kept;     // the points left after removing the table (and below it)
  // Points removed because they are inliers of another candidate larger than an object (0.5 m:
  // a wall, the floor), above the table.
  std::size_t other_planes_removed = 0;
  std::vector<PlaneCandidateReport> candidates;
};
// The plane step on `cloud` (uses the plane_* fields, up, up_max_angle_rad, table_side, viewpoint,
// cluster_side_band_m). PCL seeds its RANSAC sampler with a fixed value, so the result is
// deterministic. kInfeasible when no plane holds plane_min_inlier_fraction of the points, or when
// no candidate is a support plane (the message gives each candidate's verdict). `candidates`, when
// given, receives the candidates' reports whatever the outcome.
Expected<PlaneDetection> DetectSupportPlane(const PointCloud& cloud, const FilterOptions& options,
                                            std::vector<PlaneCandidateReport>* candidates = nullptr);

// Clusters as index lists into `cloud`, largest first, each ascending.
std::vector<std::vector<std::size_t>> EuclideanClusters(const PointCloud& cloud, double tolerance_m,
                                                        std::size_t min_points, std::size_t max_points);
// Whether a cluster stands on the plane: its lowest point is within band_m + 2 cm of it and its
// bounding box's longest side is at most 0.5 m (not a wall rising behind the table).
bool StandsOn(const PointCloud& cluster, const Plane& plane, double band_m);
// Orders `clusters` (largest first) with those standing on the plane first (stable).
void OrderStandingFirst(const Plane& plane, double band_m, std::vector<PointCloud>* clusters);
// Gives each cluster back its bottom: the points of `band` (plane-band points above the table's
// noise) whose projection on the plane falls in a cell of side cell_m (or a neighbouring cell)
// under a cluster's base (its points within 2 cm of its lowest one) go to that cluster (the larger cluster when two claim a cell).
// Returns how many points were given back.
std::size_t GiveBackBottom(const PointCloud& band, const Plane& plane, double cell_m, std::vector<PointCloud>* clusters);

// The index of the chosen cluster (choice, near_point, choice_box_* of `options`). kInfeasible when
// there is no cluster, or none has a point in the box.
Expected<std::size_t> ChooseCluster(const std::vector<PointCloud>& clusters, const FilterOptions& options);

const char* PlaneModeName(PlaneMode mode);
const char* TableSideName(TableSide side);
const char* ClusterChoiceName(ClusterChoice choice);

}  // namespace sq
