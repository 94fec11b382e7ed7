// Serial kinematic chains in standard Denavit-Hartenberg form: forward kinematics, the geometric
// Jacobian, and damped-least-squares inverse kinematics within joint limits.
//
// Link i maps frame i-1 to frame i: Rz(q_i + offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i) (standard DH,
// as iCub's iKin uses, docs/method.md section 5). The chain's pose is
//     root_from_end(q) = base * link_0(q_0) * ... * link_{n-1}(q_{n-1}) * tool.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "sq/core/geometry.h"
#include "sq/core/status.h"

namespace sq {

struct DhLink {
  std::string name;          // joint name, for messages and the JSON ("shoulder_pitch")
  double a_m = 0.0;          // link length along x_i [m]
  double d_m = 0.0;          // link offset along z_{i-1} [m]
  double alpha_rad = 0.0;    // link twist about x_i [rad]
  double offset_rad = 0.0;   // added to the joint angle [rad]
  double min_rad = -3.14159265358979;  // joint limits [rad], min <= max
  double max_rad = 3.14159265358979;
};

struct DhChain {
  Isometry3d base = Isometry3d::Identity();  // root_from_frame(-1)
  std::vector<DhLink> links;
  Isometry3d tool = Isometry3d::Identity();  // frame(n-1)_from_end

  int NumJoints() const { return static_cast<int>(links.size()); }
  // root_from_end at joint angles q (size NumJoints()).
  Isometry3d Forward(const Eigen::VectorXd& q) const;
  // Geometric Jacobian of the end frame at q: rows 0-2 d(position)/dq, rows 3-5 the angular
  // velocity per unit joint rate, both in the root frame.
  Eigen::Matrix<double, 6, Eigen::Dynamic> Jacobian(const Eigen::VectorXd& q) const;
  // Positions of every joint frame's origin (base, frame 0 ... end), root frame: for drawing.
  std::vector<Vector3d> JointPositions(const Eigen::VectorXd& q) const;
  Eigen::VectorXd MinLimits() const;
  Eigen::VectorXd MaxLimits() const;
  // The middle of every joint's range.
  Eigen::VectorXd MidRange() const;
};

// Ok when every limit is finite with min <= max and all numbers finite; names the link.
Status ValidateDhChain(const DhChain& chain);

struct IkOptions {
  // Iterations of damped least squares per start (>= 1). Default 150.
  int max_iterations = 150;
  // Damping lambda of J^T (J J^T + lambda^2 I)^-1 [m]; larger is steadier, slower. Default 0.02.
  double damping = 0.02;
  // Weight of the orientation error [m per rad] against the position error in the task vector.
  // 0 solves for position only. Default 0.1 (0.1 rad counts like 1 cm).
  double orientation_weight_m_per_rad = 0.1;
  // Stop when the position error is below this [m] and the orientation error below
  // orientation_tolerance_rad. Defaults 1e-4 m and 1e-3 rad.
  double position_tolerance_m = 1e-4;
  double orientation_tolerance_rad = 1e-3;
  // Starts: the given initial posture (or mid-range), then this many more spread over the joint
  // ranges (deterministic). Default 3.
  int extra_starts = 3;
  // A pose counts as reachable when the solution's errors are below these (method.md section 6).
  double reachable_position_m = 0.01;
  double reachable_orientation_rad = 0.1;
  // Keep every joint this far from its limits where the task allows [rad], >= 0; 0 turns it off.
  // The secondary cost sum_i ((m_i - d_i) / m_i)^2 over the joints whose distance d_i to the nearer
  // limit is below m_i = min(margin, half the joint's range) is descended in the null space of the
  // task (exact projector), so it moves no joint the pose needs; a start that meets the tolerances
  // with a lower cost is preferred; when no start meets them, the search without the margin is kept
  // if it gets closer. Not 0: on the iCub clouds 13 of 14 reachable hands had a joint within 2 deg
  // of a limit, 2 with it (docs/sq-grasp.md, "Joint limits"). Default 5 deg.
  double joint_limit_margin_rad = 0.08726646259971647;
};

struct IkResult {
  Eigen::VectorXd joints_rad;        // within the limits
  Isometry3d reached = Isometry3d::Identity();  // root_from_end at joints_rad
  double position_error_m = 0.0;     // |p_reached - p_target|
  double orientation_error_rad = 0.0;  // angle of R_reached^T R_target
  bool reachable = false;            // both errors under the IkOptions thresholds
  double limit_cost = 0.0;           // the joint-limit cost at joints_rad (IkOptions::joint_limit_margin_rad)
  int iterations = 0;                // over all starts
  double time_ms = 0.0;
};

// A joint within some distance of one of its limits.
struct JointNearLimit {
  int index = 0;
  std::string name;
  double value_rad = 0.0;
  double limit_rad = 0.0;   // the nearer limit
  double margin_rad = 0.0;  // |value - limit| >= 0
};
// The joints of `q` within `within_rad` (>= 0) of a limit, in chain order.
std::vector<JointNearLimit> JointsNearLimits(const DhChain& chain, const Eigen::VectorXd& q, double within_rad);

// The joint-limit cost of IkOptions::joint_limit_margin_rad at q (0 when the margin is 0).
double JointLimitCost(const DhChain& chain, const Eigen::VectorXd& q, double margin_rad);

// Damped least squares on the 6-vector (position error, weighted rotation-vector error), joint
// angles clamped to their limits after every step, plus the joint-limit cost's descent in the
// task's null space; several starts, the best kept (those meeting the tolerances by the joint-limit
// cost, the others by the weighted error). `initial` may be empty (mid-range).
IkResult SolveIk(const DhChain& chain, const Isometry3d& root_from_target, const IkOptions& options,
                 const Eigen::VectorXd& initial = Eigen::VectorXd());

}  // namespace sq
