// The grasp pose (paper Eq. 3-5): the hand pose that puts the palm-side half of the hand ellipsoid H
// on the object's superquadric surface, with the palm outside the object, every sampled point of H
// above the support plane, the hand axes inside the robot's approach cones, the palm inside the
// workspace box and clear of optional superquadric obstacles. Solved with Ipopt from several starts,
// with analytic first derivatives; each candidate is then checked for reachability by inverse
// kinematics on the arm's chain.
//
// Frames: everything here is in the robot's root frame (see robot.h); the hand pose is
// root_from_hand, hand axes as the columns of its rotation.
//
// Cost (mean over the L points p_i(x) of H's palm-side half; paper Eq. 3 up to the constant volume
// factor, which does not move the minimiser and is kept only in the reported `cost`):
//     kInsideOutside:         a1 a2 a3 / L * sum (F_O(p_i) - 1)^2          (the paper's form)
//     kInsideOutsidePowerE1:  a1 a2 a3 / L * sum (F_O(p_i)^e1 - 1)^2       (the reference code's)
// F^e1 grows like the squared radial scale whatever the exponents, where F itself grows like its
// 2/e1-th power (e1 = 0.1: the 20th), so the second form is far better conditioned for boxes and
// cylinders; bench/grasp_bench.cpp measures both.
//
// Rotation: R = R_start Exp(w), w a rotation vector about each start's orientation (re-centred per
// start, |w| well below pi in practice): no gimbal lock. With J_r(w) the right Jacobian of SO(3),
// d(R h)/dw = -R [h]x J_r(w).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sq/core/plane.h"
#include "sq/core/status.h"
#include "sq/core/superquadric.h"
#include "sq/grasp/kinematics.h"
#include "sq/grasp/robot.h"

namespace sq {

enum class GraspCost { kInsideOutside, kInsideOutsidePowerE1 };
const char* GraspCostName(GraspCost cost);  // "inside_outside", "inside_outside_e1"
// The Hessian of the Lagrangian Ipopt gets: forward differences of the analytic gradient of every
// term, or the cost's Gauss-Newton matrix plus forward differences of the constraints' Jacobian.
enum class GraspHessian { kFiniteDifference, kGaussNewton };

// The hand ellipsoid H, how it is sampled, and what the fingers can close on.
struct GraspHandOptions {
  // L, the points on H's palm-side half (PalmSidePoints); 0 takes the hand's `points` from the
  // robot file. 0 or 3..10000.
  int num_points = 0;
  // Stretch H's stretch axis to the object's largest semi-axis when that is longer (paper
  // III-C-3, centring the hand for lifting), less the table margin when there is a table, so that
  // a centred hand clears the table on an upright object.
  bool stretch_for_lifting = true;
  // The hand's aperture [m], >= 0; 0 turns the preference off. The fingers close along the palm
  // normal, so a grasp is only useful when the model's width along the palm normal (twice its
  // support function there, SuperquadricWidth) is at most this: starts with the palm normal along
  // an object axis that fits are tried first (then by the cones), and within a hand and for `best`
  // a fitting candidate wins over a non-fitting one of the same feasibility and reachability; when
  // nothing fits, the choice is the same as with 0. 0.09: the iCub aperture sq-eval score assumes.
  double aperture_m = 0.09;
  // The robot's closing span (robot file: closing_axis, max_aperture_m): the digits close the hand
  // along its closing axis, so a grasp is held only when the model's width along that axis is at
  // most max_aperture_m less closing_margin_m. Starts whose closing axis meets an object axis that
  // fits come first (before the aperture above), within a hand and for `best` a fitting candidate
  // wins over a non-fitting one of the same feasibility and reachability (before the aperture), and
  // a reachable start that does not fit does not count towards GraspStartOptions::
  // stop_after_reachable. Off for a hand whose robot file declares no closing axis. With a
  // hand_model the width is that of the model's part the digits close on: its surface within the
  // grip box's span across the palm and out along the normal (HandDescription::grip_min_palm). Not
  // the whole model's: a palm tilted 5-8 degrees by the cones on a 0.24 m tall box added 20-30 mm
  // of the box's height to it, and the chain's cereal_box/8 and YcbCrackerBox/3,5 had no start left
  // within the span.
  bool closing_span = true;
  // Room for the model's error within the span [m], >= 0. 0.01: about the width error of sq-fit's
  // models at 2 mm noise on the seen side.
  double closing_margin_m = 0.01;
  // The open hand at the pregrasp pose clear of the model: points every 1 cm from the hand frame's
  // x axis out to each of the robot file's table_points (the open digits' tips), moved to the
  // pregrasp, keep this radial clearance from the model (as the palm: |p| (1 - F^(-e1/2))) and this
  // height above the table [m].
  // A preference like the closing span, after it (starts, choice within a hand, `best`), and a
  // reachable start whose pregrasp is not clear does not end the starts. Negative: off; none for a
  // hand without table_points. 0.008: the open digits' largest radius (hand_model).
  double pregrasp_clearance_m = 0.008;
  // The digits close before the table stops them: every hinge digit of the robot file's hand_model,
  // its joints at open + s (closed - open) for s from 0 to 1 (the trial's ramp), sweeps until it
  // touches the model; a grasp is preferred when no sweeping digit touches the table before s
  // reaches this fraction. A preference after the aperture (choice within a hand,
  // `best`), and a reachable start that misses it does not end the starts. 0: off; none for a hand
  // without hand_model. 0.15: of the chain's YcbBanana top grasps (make -C scripts sim), those whose
  // digits met the table at s <= 0.1 did not lift, those at 0.15-0.35 did.
  double closing_table_fraction = 0.15;
  // The object's weight within the grip: the line through the model's centre along the table's
  // normal (gravity's line of action) passes through the box the closed digits enclose (robot file:
  // hand_model; HandDescription::grip_min_palm), so that the lifted object does not turn about the
  // grip. A preference after the pregrasp clearance (starts, choice within a hand, `best`), and a
  // reachable start without it does not end the starts. Off without a table or a hand_model. Not
  // off: the chain's cereal_box/3,5 and YcbCrackerBox/6, held by the narrow side with the centre
  // 0.09-0.11 m out, slipped in sq-eval simulate; held from above they lift.
  bool weight_in_grip = true;
  // The palm stays outside the object by this radial clearance, |p| (1 - F^(-e1/2)) >= it [m],
  // >= 0: room for the model's error, since the palm is checked against the true shape.
  // Not 0.01: on sq-fit's models of partial views it left the palm inside the true shape in 3-6 %
  // of the scenes at 1-2 mm noise, 0.015 in none (bench/grasp_bench.cpp --fitted-variants).
  double palm_clearance_m = 0.015;
};

// Centring H on the object across the palm normal: the offset |P (c_H - c_O)| of H's centre from
// the object's centre perpendicular to the palm normal n (P = I - n n^T). Eq. 3 alone fixes only
// the stretched axis (paper III-C-3); lifting also needs the hand centred along the fingers.
struct GraspCentringOptions {
  // Weight w of the term w |P (c_H - c_O)|^2 / s^2 added to the cost, s = H's smallest semi-axis;
  // >= 0, 0 turns it off (the paper's cost). Not 0: the same pass rate, 13.5 against 9.7 ms of CPU
  // per hand (bench/grasp_bench.cpp, "no centring term" row).
  double weight = 10.0;
  // The offset as a constraint: at most this [m], >= 0; 0: no constraint. Not the term alone: the
  // solver traded centring for the surface fit or reachability, 3-7 cm off-centre on tall boxes.
  // 0.01 leaves room for the fit's error within the 0.02 the check allows against the true shape.
  double tolerance_m = 0.01;
};

// The Ipopt starts per hand.
struct GraspStartOptions {
  // Starts per hand, 1..24: orientations aligning H's stretch axis and the palm normal with the
  // object's axes, ranked by the aperture (GraspHandOptions::aperture_m) and by how well they meet
  // the approach cones; tried in that order.
  int count = 8;
  // Stop trying starts once this many gave feasible, reachable candidates that meet every
  // preference of GraspHandOptions (closing span, pregrasp clearance, aperture, closing table
  // fraction), >= 0; 0 tries them all. Not 2: with the centring constraint the first reachable start passes as often as the
  // better of two, at about half the CPU time.
  int stop_after_reachable = 1;
};

// The support plane (ComputeGrasps's table_root).
struct GraspTableOptions {
  // Clearance of H's palm-side half above the table [m]; negative takes the robot file's
  // table.margin_m.
  double margin_m = -1.0;
  // The table as ONE constraint, the exact height of the lowest point of H's continuous palm-side
  // half (closed form for an ellipsoid H, exponents 1, 1; C1 in the pose), instead of one row per
  // sampled point (always used when H is not an ellipsoid). Stronger than the per-point rows and
  // far cheaper: ~14 instead of ~80 rows in the KKT system (timed by grasp_bench --solver-rows).
  bool exact_constraint = true;
};

// The camera that saw the object: the approach is then chosen robust to the fit's error on the
// side the camera did not see. A fit of a partial view gets the visible surface right but not the
// hidden depth (boxes grow by 2-6 cm behind), which moves the model's centre along the viewing
// direction d. With the palm normal n along d (the hand approaching from the seen side), that
// error lies along n, which neither the across-palm centring (P = I - n n^T) nor the palm on the
// seen surface depends on. d is the direction from the camera to the model's centre, projected
// onto the support plane when there is one (the plane pins the model's bottom, so the
// hidden-depth error lies in it).
struct GraspViewpointOptions {
  // The camera's position, root frame [m], finite; unset: no preference.
  std::optional<Vector3d> position_root;
  // The palm normal within this angle of d [rad], (0, pi], as one more approach cone (the starts
  // are ranked by it too). When it leaves no hand a feasible, reachable grasp (the iCub's arm
  // cannot turn its palm away from its own eyes for every object), every hand is solved again
  // without it; `best` prefers view-aligned candidates. 45 deg: 30 and 60 deg measured no better
  // (grasp_bench --fitted-view).
  double half_angle_rad = 0.7853981633974483;
  // The starts tried with the view cone (the best-ranked of GraspStartOptions::count) before
  // giving up on it, 1..24. Not 8: as good on the fitted-model rows, at a fraction of the time the
  // unreachable ones cost (grasp_bench --fitted-view).
  int starts = 2;
};

// Ipopt, and the test its result must pass.
struct GraspSolverOptions {
  // Ipopt's tolerance on the scaled NLP error (tol), > 0.
  double tolerance = 1e-6;
  // Ipopt's constraint violation tolerance (constr_viol_tol), > 0.
  double constraint_tolerance = 1e-6;
  // Ipopt's iteration cap per start (max_iter), >= 1.
  int max_iterations = 200;
  // Hessian of the Lagrangian (see GraspHessian). Not kGaussNewton: the same pass rate, slower
  // (linear convergence on a non-zero-residual fit; grasp_bench --solver-rows).
  GraspHessian hessian = GraspHessian::kFiniteDifference;
  // Ipopt's barrier parameter update: adaptive (quality-function oracle, true) or monotone
  // Fiacco-McCormick (false). Monotone measured no better (grasp_bench --solver-rows).
  bool adaptive_mu = true;
  // Ipopt's linear solver: the dense one of ipopt_dense_solver.h (true) or Debian's MUMPS (false).
  // Not MUMPS: about 5x the time per iteration on these small systems (bench/grasp_bench.cpp).
  bool dense_kkt_solver = true;
  // A start's result counts as feasible when no constraint or bound is violated by more than
  // this, > 0 (metres for the palm and the table, cosine for the cones, (offset / s)^2 for the
  // centring, F^e1 for the obstacles).
  double feasibility_tolerance = 1e-4;
};

// The arm's inverse kinematics on each candidate.
struct GraspReachabilityOptions {
  // Run IK on each feasible start's result and prefer reachable ones (within a hand and for
  // `best`). GraspStartOptions::stop_after_reachable counts reachable candidates, so without the
  // check every start is tried.
  bool check = true;
  IkOptions ik;  // the IK solver (kinematics.h); its joint_limit_margin_rad also says which joints
                 // are reported near a limit (GraspCandidate::joints_near_limit)
  // Also solve the IK of the pregrasp pose, from the grasp's joint angles (the arm moves between
  // the two): GraspCandidate::pregrasp_reach.
  bool pregrasp = true;
};

struct GraspOptions {
  // Cost form (see the file comment). Not kInsideOutside: the same pass rate at 18.3 against 9.7 ms
  // of CPU per hand (worse conditioned; bench/grasp_bench.cpp, "cost (F - 1)^2" row).
  GraspCost cost = GraspCost::kInsideOutsidePowerE1;
  GraspHandOptions hand;
  GraspCentringOptions centring;
  GraspStartOptions starts;
  GraspTableOptions table;
  GraspViewpointOptions viewpoint;  // off unless viewpoint.position_root is set
  // Extra obstacles, root frame, each a valid superquadric: every sampled point of H and the palm
  // keep F^e1 >= 1 for each.
  std::vector<Superquadric> obstacles;
  GraspSolverOptions solver;
  GraspReachabilityOptions reachability;
};

// Ok when every field is in range; the message names the field ("hand.num_points: ...").
Status ValidateGraspOptions(const GraspOptions& options);

struct ConeValue {
  std::string axis;
  double angle_rad = 0.0;       // between the hand axis and the cone's direction
  double half_angle_rad = 0.0;  // the cone's
};

// What the preferences of GraspHandOptions read of a solved hand pose, computed once per start.
struct GraspMeasures {
  double width_m = 0.0;  // the model's width along the palm normal [m] (aperture_m)
  // The model's width along the hand's closing axis [m] (within the grip box with a hand_model:
  // GraspHandOptions::closing_span).
  double closing_width_m = 0.0;
  // The least clearance of the open hand's points at the pregrasp from the model (radial) and the
  // table (GraspHandOptions::pregrasp_clearance_m) [m]; inf without table_points.
  double pregrasp_clearance_m = 0.0;
  // Whether gravity's line through the model's centre passes through the grip box
  // (GraspHandOptions::weight_in_grip); unset when not evaluated (option off, no table, no grip).
  std::optional<bool> weight_in_grip;
  // The closing fraction at which a digit's sweep first touches the table
  // (GraspHandOptions::closing_table_fraction); 1 when none does or the hand has no hand_model.
  double closing_table_fraction = 1.0;
};

struct GraspCandidate {
  std::string hand;
  Isometry3d root_from_hand = Isometry3d::Identity();
  Superquadric hand_ellipsoid;  // H as posed (after stretching), root frame
  bool stretched = false;
  Isometry3d root_from_pregrasp = Isometry3d::Identity();
  GraspMeasures measures;      // of the chosen start
  double cost = 0.0;           // Eq. 3 in the form named by `cost_form`, volume factor included
  double objective = 0.0;      // what Ipopt minimised: mean surface term + centring term
  double centre_offset_m = 0.0;  // H's centre from the model's, perpendicular to the palm normal
  // The hand's closing axis as posed (root frame, unit; robot file: closing_axis), the most the
  // model's width along it may be (max_aperture_m - closing_margin_m; 0 when the hand has no span
  // or closing_span is off) and the robot file's max_aperture_m (0: not declared).
  Vector3d closing_axis_root = Vector3d::UnitX();
  double closing_span_m = 0.0;
  double max_aperture_m = 0.0;
  // The box the closed digits enclose (HandDescription::grip_min_palm), posed: root_from_grip_box
  // maps its centred frame (x the hand's x, y across the palm, z the palm normal) to root, and
  // grip_half_size is its half extents; unset without a hand_model. closing_width_m is measured on
  // the model's surface within its cross-section (its y and z extent).
  std::optional<Isometry3d> root_from_grip_box;
  Vector3d grip_half_size = Vector3d::Zero();
  // With a viewpoint (GraspViewpointOptions::position_root): whether the view cone was applied
  // (false: dropped for this hand because it left no feasible, reachable grasp), and the palm
  // normal's angle from d [rad].
  bool view_aligned = false;
  std::optional<double> view_angle_rad;  // set only with a viewpoint
  std::string cost_form;
  std::string status;          // Ipopt's return status of the chosen start
  bool feasible = false;       // all constraints and bounds hold (feasibility_tolerance)
  double time_ms = 0.0;        // the whole hand: every start, its solve and its IK
  double solve_time_ms = 0.0;  // Ipopt only, all starts
  int iterations = 0;          // Ipopt iterations of the chosen start
  int starts_tried = 0;
  int starts_feasible = 0;
  int start_chosen = -1;
  // Constraint values at the solution.
  double palm_clearance_m = 0.0;         // radial clearance of the palm from the model [m]
  double table_clearance_m = 0.0;        // lowest point of H's palm-side half above the table: exact
                                         // (ellipsoid H) or min over the sampled points (inf without plane)
  std::vector<ConeValue> cones;
  double obstacle_value = 0.0;           // min over obstacles and points of F^e1 - 1 (inf if none)
  bool in_workspace = true;
  std::optional<IkResult> reach;         // when reachability.check
  // The joints of `reach` within the IK's joint_limit_margin_rad of a limit (at the limit when
  // the margin is 0): the task pins them there.
  std::vector<JointNearLimit> joints_near_limit;
  std::optional<IkResult> pregrasp_reach;  // the pregrasp pose's IK (reachability.pregrasp)
  std::vector<JointNearLimit> pregrasp_joints_near_limit;
  std::vector<std::string> joint_names;
  std::vector<Vector3d> points_root;     // the sampled points of H, root frame (for checks, meshes)
};

struct GraspResult {
  Status status;                 // ok, kInfeasible (no feasible candidate), kInvalidInput ...
  std::vector<GraspCandidate> grasps;  // one per hand tried, in the order asked
  int best = -1;                 // index into grasps; -1 when none is feasible
  std::string message;           // why, when not ok or when the best is not reachable
  double time_ms = 0.0;
};

// Grasps for `hands` (names in the robot file) on `object` (root frame) standing on `table_root`
// (required when robot.table_required). `best`: feasible and reachable first, then (with a
// viewpoint) view-aligned, then the preferences of GraspHandOptions (closing span, pregrasp
// clearance, weight in the grip, aperture), then lowest cost: the order the starts of a hand are
// chosen by too (docs/method.md 4.5).
GraspResult ComputeGrasps(const Superquadric& object, const std::optional<Plane>& table_root,
                          const RobotDescription& robot, const std::vector<std::string>& hands,
                          const GraspOptions& options);

// The width of `object` along the unit direction `direction_root` [m]: twice its support function,
// max over the surface of direction . (p - centre), in closed form (see grasp.cpp).
double SuperquadricWidth(const Superquadric& object, const Vector3d& direction_root);

// GraspHandOptions::closing_table_fraction's measure at the hand pose root_from_hand: the least
// closing fraction s (steps of 0.05) at which a hinge digit of hand.model (its phalanges sampled
// every quarter) comes within its radius of the table while it has not come within its radius of
// `object` (a digit that has stops there); 1 when none does, without a table or a hand model.
double ClosingTableFraction(const Superquadric& object, const std::optional<Plane>& table, const HandDescription& hand,
                            const Isometry3d& root_from_hand);

// The points L on the palm-side half of H, in H's own frame, scaled by `size`: a Fibonacci spiral
// on the unit hemisphere around `towards_palm` (uniform in area on the sphere, distinct), mapped by
// the semi-axes.
std::vector<Vector3d> PalmSidePoints(const Vector3d& size, const Vector3d& towards_palm, int count);

// One hand's optimisation problem at x = (t, w) with R = r_start Exp(w), as Ipopt sees it: for
// checking the analytic derivatives. Constraint order: palm clearance, the table (one exact row,
// or one per point; when a plane is given), the cones, the centring (when its tolerance is > 0),
// the obstacles per point and palm.
struct GraspProblemEvaluation {
  double objective = 0.0;
  Eigen::Matrix<double, 6, 1> gradient = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::VectorXd constraints, lower, upper;
  Eigen::Matrix<double, Eigen::Dynamic, 6> jacobian;
};
Expected<GraspProblemEvaluation> EvaluateGraspProblem(const Superquadric& object, const std::optional<Plane>& table,
                                                       const RobotDescription& robot, const HandDescription& hand,
                                                       const GraspOptions& options, const Matrix3d& r_start,
                                                       const Eigen::Matrix<double, 6, 1>& x);

// The grasp document of docs/design.md. Poses are written in the input frame
// (input_from_root = root_from_input^-1); when that is not the identity each candidate also
// carries a "root" block and the document the "root_from_input" matrix.
nlohmann::json GraspResultToJson(const GraspResult& result, const Superquadric& object_input,
                                 const std::optional<Plane>& table_input, const Isometry3d& root_from_input);

// The posed hand ellipsoid of a candidate and its frame axes (x red, y green, z blue, 0.1 m),
// in the input frame, for viewing.
TriangleMesh GraspMesh(const GraspCandidate& candidate, const Isometry3d& input_from_root);

}  // namespace sq
