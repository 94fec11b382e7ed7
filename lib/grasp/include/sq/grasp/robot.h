// A robot description for grasping, read from a YAML file (robot/icub.yaml; the schema is in
// docs/sq-grasp.md): for each hand the graspable ellipsoid H and its pose in the hand frame, the
// palm normal, how many points are sampled on H's palm-side half, the workspace bounds and the
// approach-direction cones in the root frame, the pre-grasp offset, and the arm's DH chain. Another
// robot is another file, with no code change.
//
// Frames: the hand frame is the end frame of the arm chain (iCub: x towards the fingers, y across
// the palm, z the palm normal, out of the palm for the right hand and out of the back of the left
// hand). Everything else is in the robot's root frame; `root_from_camera`, when given, maps the
// frame of the clouds and fitted models into it.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sq/core/geometry.h"
#include "sq/core/plane.h"
#include "sq/core/status.h"
#include "sq/grasp/hand_model.h"
#include "sq/grasp/kinematics.h"

namespace sq {

// The hand axis `axis_hand` (unit, hand frame) must stay within `half_angle_rad` of `direction_root`
// (unit, root frame): (R axis_hand) . direction_root >= cos(half_angle_rad).
struct ApproachCone {
  std::string axis_name;  // "x", "y", "z" or "-x" ... as written in the file
  Vector3d axis_hand = Vector3d::UnitX();
  Vector3d direction_root = Vector3d::UnitX();
  double half_angle_rad = 0.5;
};

struct HandDescription {
  std::string name;  // "right", "left", ...
  // The graspable volume H, an ellipsoid-like superquadric fixed to the hand.
  Vector3d ellipsoid_size_m{0.03, 0.06, 0.03};      // semi-axes, in H's own frame
  Eigen::Vector2d ellipsoid_epsilon{1.0, 1.0};      // exponents (e1, e2), (0, 2)
  Vector3d ellipsoid_center_hand = Vector3d::Zero();  // H's centre in the hand frame [m]
  Matrix3d hand_from_ellipsoid = Matrix3d::Identity();
  // H's semi-axis (0, 1, 2, in H's frame) stretched to the object's largest semi-axis for lifting
  // (paper III-C-3), or -1 for none.
  int stretch_axis = 1;
  Vector3d palm_normal_hand = Vector3d::UnitZ();  // unit, out of the palm, hand frame
  int num_points = 32;  // L, points on the palm-side half of H (>= 3)
  Vector3d workspace_min_root{-1, -1, -1};  // bounds on the hand (palm) position [m]
  Vector3d workspace_max_root{1, 1, 1};
  std::vector<ApproachCone> cones;
  Vector3d pregrasp_offset_hand = Vector3d::Zero();  // pre-grasp position = grasp + R * offset [m]
  // Further hand-frame points [m] that stay table.margin_m above the table, like H's palm-side half:
  // the open digits' tips, which reach beyond H (robot file: table_points).
  std::vector<Vector3d> table_points_hand;
  // The direction the digits close the hand along (unit, hand frame; iCub: x, fingers against the
  // thumb; a parallel jaw: the jaws' axis) and the widest object the closed hand holds across it
  // [m] (robot file: closing_axis, max_aperture_m); max_aperture_m 0: not declared.
  Vector3d closing_axis_hand = Vector3d::UnitX();
  double max_aperture_m = 0.0;
  // The hand's palm and digits (robot file: hand_model), when given: the simulated hand of
  // sq-eval simulate, and the digits' closing sweep of GraspHandOptions::closing_table_fraction.
  std::optional<HandModel> model;
  // The box the closed digits enclose, in the palm frame of hand_model (x the hand's x, z the palm
  // normal, y = z x x) [m]: between the digits' bases along x, over their bases and radii along y,
  // from the palm out to the farthest digit's reach along z (GripBox of `model`). Read
  // only for GraspHandOptions::weight_in_grip; has_grip false without a hand_model.
  bool has_grip = false;
  Vector3d grip_min_palm = Vector3d::Zero(), grip_max_palm = Vector3d::Zero();
  DhChain arm;  // root_from_hand(q)
};

struct RobotDescription {
  std::string name;
  std::string source;  // the file it came from, for messages
  std::optional<Isometry3d> root_from_camera;
  // The support plane in the root frame when the robot knows it (iCub: z = -0.19 m).
  std::optional<Plane> table_root;
  // True when a grasp needs a table plane (from the file, --table or --plane).
  bool table_required = true;
  // Clearance of every sampled point of H above the table [m].
  double table_margin_m = 0.01;
  std::vector<HandDescription> hands;  // in file order
  // sq-grasp --root-from-table (sq/grasp/camera_pose.h): where the model's centre is put on the
  // table [m, root frame; the height is ignored] and the direction the camera looks along (unit,
  // root frame). Without an object position the file does not support --root-from-table.
  std::optional<Vector3d> placement_object_root;
  Vector3d placement_view_direction_root = -Vector3d::UnitX();
  // The cameras as chains: root_from_eye(q), the end frame the camera's optical frame (x right,
  // y down, z forward), by name ("left", "right").
  std::map<std::string, DhChain> eyes;

  const HandDescription* FindHand(const std::string& name) const;
};

// Parses the YAML text; `source` names it in messages ("robot/icub.yaml: hands.right.ellipsoid.size:
// expected 3 numbers"). Never throws.
Expected<RobotDescription> ParseRobotYaml(const std::string& text, const std::string& source);
Expected<RobotDescription> ReadRobotFile(const std::string& path);

}  // namespace sq
