// root_from_camera, the pose of the camera that saw a cloud in the robot's root frame, from what a
// user has: the table seen in the cloud with the robot's own table, the robot's eye chain at its
// joint angles, or a calibration file (docs/sq-grasp.md, "Frames").
#pragma once

#include <string>

#include <Eigen/Core>

#include "sq/core/geometry.h"
#include "sq/core/plane.h"
#include "sq/core/status.h"
#include "sq/grasp/robot.h"

namespace sq {

// A camera that is not the robot's (a depth camera on a tripod) put over the robot's table:
// - rotation: the table normal seen in the camera frame goes to the robot's table normal, and the
//   camera's optical axis (z), projected onto the table, to `view_direction_root` projected onto
//   the table (the camera looks the way the robot looks); a camera looking straight down (optical
//   axis within 1 degree of the normal) uses its image's up (-y) instead of its optical axis;
// - translation: the seen table onto the robot's table, and `anchor_camera` (the model's centre)
//   over `anchor_root` (the robot file's placement.object_position; its height is ignored).
struct TablePlacement {
  Plane table_camera;  // the table in the camera frame, normal towards the objects (sq-filter --table)
  Plane table_root;    // the robot's table in its root frame, normal up
  Vector3d view_direction_root = -Vector3d::UnitX();  // not along the table normal
  Vector3d anchor_camera = Vector3d::Zero();  // camera frame [m]
  Vector3d anchor_root = Vector3d::Zero();    // root frame [m]
};
// kInvalidInput when the camera is not above the table (table_camera.offset <= 0: the normal points
// away from it) or the view direction is (within 1 degree) along the table normal.
Expected<Isometry3d> RootFromCameraOnTable(const TablePlacement& placement);

// root_from_camera of the robot's eye `eye` (a key of robot.eyes) at `joints_rad` (one per joint of
// that chain, in its order, within its limits): kInvalidArgument naming the eye or the joint.
Expected<Isometry3d> RootFromEye(const RobotDescription& robot, const std::string& eye,
                                 const Eigen::VectorXd& joints_rad);

// A calibration file's transform: 12 numbers (the rows of [R | t]) or 16 (a 4x4 matrix, last row
// 0 0 0 1) with any separators, or JSON: a 4x4 list of rows, or an object whose "root_from_camera"
// or "root_from_input" holds one. The rotation block must be a rotation within 1e-4 (it is then
// made exact). `name` labels messages.
Expected<Isometry3d> ParseRootFromCamera(const std::string& text, const std::string& name);
Expected<Isometry3d> ReadRootFromCamera(const std::string& path);

}  // namespace sq
