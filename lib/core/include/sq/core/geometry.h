// Frames, rotations and their conversions: the one place the conventions are written down.
//
// Conventions (used by every module and every file):
// - Units are metres and radians.
// - A pose `a_from_b` maps coordinates in frame b to frame a: p_a = a_from_b * p_b. Compositions
//   chain: root_from_hand = root_from_camera * camera_from_hand.
// - A rotation matrix R = a_from_b.linear() holds the axes of frame b, expressed in frame a, as its
//   columns ("object axes as columns" in docs/design.md).
// - rpy = (roll, pitch, yaw) with R = Rz(yaw) * Ry(pitch) * Rx(roll).
// - Quaternions are written [qx, qy, qz, qw] in files, with qw >= 0.
// - Axis-angle is [ax, ay, az, angle] with a unit axis and angle in [0, pi] (iCub's Cartesian
//   controller format).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace sq {

using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using Eigen::Vector4d;

// R = Rz(yaw) Ry(pitch) Rx(roll).
Matrix3d RotationFromRpy(const Vector3d& rpy);
// Inverse of RotationFromRpy; pitch in [-pi/2, pi/2]. At pitch = +-pi/2 (gimbal lock) roll is set
// to 0 and yaw carries the whole rotation about z.
Vector3d RpyFromRotation(const Matrix3d& rotation);

// [qx, qy, qz, qw] with qw >= 0.
Vector4d QuaternionXyzwFromRotation(const Matrix3d& rotation);
Matrix3d RotationFromQuaternionXyzw(const Vector4d& q_xyzw);

// [ax, ay, az, angle], unit axis, angle in [0, pi]; the identity gives [0, 0, 1, 0].
Vector4d AxisAngleFromRotation(const Matrix3d& rotation);

// Exponential map of so(3): the rotation by |w| radians about w / |w|. Exact for small |w|.
Matrix3d RotationFromRotationVector(const Vector3d& w);
Vector3d RotationVectorFromRotation(const Matrix3d& rotation);

// [w]x, the cross-product matrix: Skew(w) * v = w x v.
Matrix3d Skew(const Vector3d& w);

// The nearest rotation (polar decomposition through the SVD), det = +1.
Matrix3d NearestRotation(const Matrix3d& m);

// True when m is orthonormal with det +1 within `tolerance` (max abs entry of m^T m - I).
bool IsRotation(const Matrix3d& m, double tolerance = 1e-6);

// Angle in [0, pi] of the rotation a^T b.
double RotationAngleBetween(const Matrix3d& a, const Matrix3d& b);

}  // namespace sq
