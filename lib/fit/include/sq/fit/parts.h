// Multi-superquadric models of complex objects (a drill, a mug with its handle): split the cloud
// into parts, fit one superquadric per part, and merge neighbouring parts that one superquadric
// explains as well as two. The paper names this as future work; superquadric-lib splits by planes
// and merges by thresholds on axes and sections. Here the merge test is the fit itself: two parts
// merge when the superquadric fitted to their union is about as close to the union's points as
// the two separate ones are to theirs, which needs no shape-specific thresholds.
#pragma once

#include <functional>
#include <vector>

#include <nlohmann/json.hpp>

#include "sq/core/cloud.h"
#include "sq/core/status.h"
#include "sq/core/superquadric.h"

namespace sq {

struct FitOptions;  // sq/fit/fit.h; declared only, so that FitParts stays independent of the single fit

// Fits one superquadric to a cloud (e.g. a wrapper around FitSuperquadric).
using PartFitter = std::function<Expected<Superquadric>(const PointCloud& cloud)>;

// The fitter of sq-fit --parts and of the evaluation pipeline's parts line: FitSuperquadric with
// `options` on each part (without the viewing-side estimate and with the one-sided support
// penalty: a part is no cap facing the sensor and need not touch the table), returning its
// superquadric or the fit's failure status. The options are
// copied into the fitter, which may therefore outlive the caller's object.
PartFitter PartFitterFor(const FitOptions& options);

struct PartsOptions {
  // Recursive splits by a plane through the centroid normal to the main principal axis; at most
  // 2^max_depth parts. Range 0..5.
  int max_depth = 3;
  // A segment with fewer points than this is not split further, and a part needs at least this
  // many points to be fitted on its own (>= 11).
  std::size_t min_points_per_part = 150;
  // Two parts are neighbours when their closest points are within this share of the object's
  // largest extent (range (0, 1]).
  double adjacency = 0.05;
  // A merge is accepted when the union's mean radial distance is at most
  // max(mean of the two) * (1 + merge_tolerance) + merge_slack_m.
  double merge_tolerance = 0.25;
  double merge_slack_m = 0.0005;
};

struct SuperquadricPart {
  Superquadric model;
  std::vector<std::size_t> point_indices;  // into the input cloud
  double mean_distance_m = 0.0;            // mean radial distance of its points to the model
  // {"superquadric": SuperquadricToJson(model), "points": N, "mean_distance_m": ...}
  nlohmann::json ToJson() const;
};

struct PartsResult {
  std::vector<SuperquadricPart> parts;  // largest first
  int leaves = 0;                       // parts after splitting, before merging
  int merges = 0;
  int fits = 0;                         // fitter calls
  double time_ms = 0.0;
  // The statistics (not the parts): {"count", "leaves", "merges", "fits", "time_ms"}.
  nlohmann::json ToJson() const;
};

Expected<PartsResult> FitParts(const PointCloud& cloud, const PartFitter& fitter, const PartsOptions& options = {});

// Mean radial distance (superquadric.h) of the points to the model, world frame.
double MeanRadialDistance(const Superquadric& model, const std::vector<Eigen::Vector3d>& points);

}  // namespace sq
