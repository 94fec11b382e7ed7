// Scores of a fitted superquadric and of a grasp against the TRUE shape of a benchmark scene
// (docs/method.md section 6). The grasp checks are geometric proxies for a successful grasp,
// computed offline; they are not a robot's success rate.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sq/core/plane.h"
#include "sq/core/status.h"
#include "sq/core/superquadric.h"
#include "sq/eval/true_shape.h"

namespace sq {

struct FitScoreOptions {
  // Chamfer: points of one full surface queried against points of the other, both ways.
  std::size_t chamfer_query_samples = 5000;       // >= 1
  std::size_t chamfer_reference_samples = 20000;  // >= 1
  // Monte Carlo points for the volume IoU, uniform in the union of both bounding boxes (>= 1). The
  // standard error of the IoU is about sqrt(IoU (1 - IoU) / (share of the box in the union * n)).
  std::size_t iou_samples = 20000;
  std::uint64_t seed = 7;
};

struct FitScore {
  // Symmetric Chamfer distance of the full closed surfaces [m], and its two directions.
  double chamfer_m = 0.0, chamfer_truth_to_fit_m = 0.0, chamfer_fit_to_truth_m = 0.0;
  double iou = 0.0;  // volume intersection over union, in [0, 1]
  // Canonical form: each true box axis is matched to the fitted axis most parallel to it (the
  // permutation maximising the summed |cosines|), which undoes the axis-permutation and
  // 180-degree-flip symmetries of the parameters.
  Vector3d size_true_m = Vector3d::Zero();   // the truth's canonical half extents
  Vector3d size_fit_m = Vector3d::Zero();    // the fitted semi-axes along the matched axes
  double size_error_max_m = 0.0;             // max |size_fit - size_true|
  double center_error_m = 0.0;               // |fit centre - true box centre|
  double centroid_error_m = 0.0;             // |fit centre - true centroid|
  // Largest angle between a true axis of distinct length (not within 10 % of another) and its
  // matched fitted axis [rad]; 0 when all three lengths are alike (a sphere or cube).
  double axis_error_rad = 0.0;
  nlohmann::json ToJson() const;
};

Status ValidateFitScoreOptions(const FitScoreOptions& options);
// `truth_samples`: uniform samples of the true surface to use (at least max(query, reference)
// samples; their first ones are used) when the caller scores several fits of one truth; nullptr
// (or too few) draws them (seed options.seed).
FitScore ScoreFit(const TrueShape& truth, const Superquadric& fit, const FitScoreOptions& options,
                  const std::vector<Vector3d>* truth_samples = nullptr);
// A multi-superquadric model (sq/core/superquadric_union.h) scored as the union of its parts: the Chamfer
// distance against samples of the union's surface (each part's samples outside the other parts),
// the IoU with the union's solid. The canonical size and centre are the half extents and centre
// of the union's surface along the true box axes (no single part's semi-axes describe the
// object); the centroid and axis errors are NaN (not defined for a union). One part: ScoreFit.
FitScore ScoreFitParts(const TrueShape& truth, const std::vector<Superquadric>& parts,
                       const FitScoreOptions& options);

// The volume IoU of two solids given by inside tests, by Monte Carlo over the box [lo, hi].
double MonteCarloIou(const std::function<bool(const Vector3d&)>& inside_a,
                     const std::function<bool(const Vector3d&)>& inside_b, const Vector3d& lo, const Vector3d& hi,
                     std::size_t samples, std::uint64_t seed);

struct GraspScoreOptions {
  // The palm-side half of the posed hand ellipsoid must stay at least this far above the table [m].
  double min_table_clearance_m = 0.0;
  // Largest distance between the hand ellipsoid's centre and the true centroid, measured
  // perpendicular to the palm normal [m] (method.md section 6: "centred for lifting").
  double max_offset_m = 0.02;
  // The hand's aperture [m]: the object's width along the palm normal must not exceed it, for a
  // candidate that does not carry its hand's closing axis and span (sq-grasp writes closing_axis
  // and max_aperture_m when the robot file declares them: the width is then measured along that
  // axis and held against that span, which is what the simulated hand closes on). Default: an
  // assumption for the iCub hand, not a measured value; set it for another hand.
  double aperture_m = 0.09;
  // Reachability as reported by sq-grasp; when the report carries IK residuals they must be below
  // these (method.md section 6: position error < 1 cm, orientation < 0.1 rad).
  double max_position_error_m = 0.01;
  double max_orientation_error_rad = 0.1;
  // A candidate without any reachability report fails when true.
  bool require_reachability = true;
  // Points on the hand ellipsoid for the clearance (>= 10), when it is not an ellipsoid (e != 1, 1);
  // an ellipsoid's clearance is computed exactly.
  std::size_t ellipsoid_samples = 500;
  std::size_t surface_samples = 4000;   // points on the true surface for width and distances
  std::uint64_t seed = 11;
};

// One check: its measured value, the limit it is held against, and whether it passed.
struct ScoreCheck {
  std::string name;
  bool passed = false;
  double value = 0.0;
  double limit = 0.0;
  std::string reason;  // why it failed ("" when it passed)
};

// The box the closed digits enclose (sq-grasp's `grip_box`, from the robot file's hand_model), posed
// in the grasp document's frame. sq-grasp measures the closing width on the model's surface within
// the box's cross-section (its second and third axes: across the palm and out along the palm
// normal); the score measures the true surface the same way, so that the two agree.
struct GripBox {
  Vector3d center = Vector3d::Zero();
  Matrix3d rotation = Matrix3d::Identity();  // columns: the box's axes (palm x, across, palm normal)
  Vector3d half_size = Vector3d::Zero();     // half extents along those axes [m]
  // Whether p lies within the box's extent along its second and third axes (the first, the
  // closing direction, is where the width is measured and is not a limit).
  bool InCrossSection(const Vector3d& p) const;
};

// A posed hand, as read from one candidate of the grasp document.
struct HandPose {
  std::string hand;  // "right" / "left"
  Vector3d position = Vector3d::Zero();  // palm origin
  Matrix3d rotation = Matrix3d::Identity();
  Superquadric ellipsoid;  // the hand ellipsoid as posed (after stretching)
  bool feasible = true;
  double time_ms = 0.0;
  // Reachability as reported: nullopt when the candidate says nothing about it.
  std::optional<bool> reachable;
  std::optional<double> position_error_m, orientation_error_rad;
  // The direction the digits close along (unit, the document's frame) and the widest object they
  // close around [m], when the candidate carries them (closing_axis, max_aperture_m).
  std::optional<Vector3d> closing_axis;
  std::optional<double> max_aperture_m;
  // With closing_axis: the width is measured within this box only (the candidate's grip_box).
  std::optional<GripBox> grip_box;
};

struct GraspCandidateScore {
  std::string hand;
  bool feasible = true;
  double time_ms = 0.0;
  std::vector<ScoreCheck> checks;
  bool passed = false;  // every check passed
  // Measured quantities (also inside `checks`), for tables.
  double table_clearance_m = 0.0;          // min height over the table of the palm-side half
  double whole_ellipsoid_clearance_m = 0;  // the same over the whole ellipsoid (reported only)
  bool palm_inside = false;
  double palm_surface_distance_m = 0.0;    // to the nearest true surface sample, < 0 inside
  double offset_m = 0.0;                   // perpendicular to the palm normal
  double offset_along_normal_m = 0.0;      // along it (reported only)
  double width_m = 0.0;                    // object width along the closing axis, else the palm normal
  // A grasp on one part of a multi-superquadric model (ScorePartsGraspDocument): that part's index
  // and how many true surface samples its region holds; -1 and 0 for a single-model grasp.
  int part = -1;
  std::size_t part_region_samples = 0;
  nlohmann::json ToJson() const;
};

struct GraspScore {
  int best = -1;
  std::vector<GraspCandidateScore> candidates;
  bool passed = false;  // the best candidate passed
  nlohmann::json ToJson() const;
};

// Scores one posed hand against the true shape and the table.
// `surface`: samples of the true surface to use (options.surface_samples of them, seed + 1) when
// the caller scores several hands on one truth; nullptr draws them.
GraspCandidateScore ScoreHand(const TrueShape& truth, const Plane& table, const HandPose& hand,
                              const GraspScoreOptions& options, const std::vector<Vector3d>* surface = nullptr);
// Reads candidate `index` of a grasp document (design.md); `context` prefixes messages.
Expected<HandPose> HandPoseFromJson(const nlohmann::json& candidate, const std::string& context);
// Scores every candidate of a grasp document; `best` comes from the document. `surface`: as for
// ScoreHand (nullptr draws options.surface_samples of them, seed + 1).
Expected<GraspScore> ScoreGraspDocument(const TrueShape& truth, const Plane& table, const nlohmann::json& grasp_doc,
                                        const GraspScoreOptions& options, const std::string& context,
                                        const std::vector<Vector3d>* surface = nullptr);

// The true surface region each part of a multi-superquadric model stands for: the label of the
// part whose surface is nearest (Euclidean, against `part_samples` uniform samples of each part's
// surface, seed) to each point. One label per point, in [0, parts.size()).
std::vector<int> AssignToNearestPart(const std::vector<Superquadric>& parts, const std::vector<Vector3d>& points,
                                     std::size_t part_samples = 4000, std::uint64_t seed = 3);

// ScoreGraspDocument for a grasp document of sq-grasp on a multi-part model (a "parts" list of
// two or more, a "part" index per candidate). A hand that takes one part is judged on what it
// closes on: "centred" measures its centre, across the palm, against the centroid (mean of the
// uniform surface samples) of that part's TRUE region, the true surface samples nearest to the
// part (AssignToNearestPart), and "width" is that region's width along the palm normal. The
// safety checks, palm outside the true solid, the palm-side half above the table, feasible and
// reachable, stay against the whole true shape. A part whose region is empty fails both. A
// document without parts, or with one, is scored exactly as ScoreGraspDocument does.
Expected<GraspScore> ScorePartsGraspDocument(const TrueShape& truth, const Plane& table, const nlohmann::json& grasp_doc,
                                             const GraspScoreOptions& options, const std::string& context,
                                             const std::vector<Vector3d>* surface = nullptr);

}  // namespace sq
