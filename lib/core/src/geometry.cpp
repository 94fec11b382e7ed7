#include "sq/core/geometry.h"

#include <cmath>

#include <Eigen/SVD>

namespace sq {

Matrix3d RotationFromRpy(const Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Vector3d::UnitX()))
      .toRotationMatrix();
}

Vector3d RpyFromRotation(const Matrix3d& r) {
  // R = Rz(y) Ry(p) Rx(r): r20 = -sin p, r21 = cos p sin r, r22 = cos p cos r,
  // r10 = sin y cos p, r00 = cos y cos p.
  const double sp = -r(2, 0);
  if (std::abs(sp) > 1.0 - 1e-12) {
    const double pitch = std::copysign(M_PI / 2.0, sp);
    // Gimbal lock: only yaw - sign(sp) * roll is defined; put it all in yaw.
    const double yaw = std::atan2(-r(0, 1), r(1, 1));
    return Vector3d(0.0, pitch, yaw);
  }
  return Vector3d(std::atan2(r(2, 1), r(2, 2)), std::asin(sp), std::atan2(r(1, 0), r(0, 0)));
}

Vector4d QuaternionXyzwFromRotation(const Matrix3d& rotation) {
  Eigen::Quaterniond q(rotation);
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;
  return Vector4d(q.x(), q.y(), q.z(), q.w());
}

Matrix3d RotationFromQuaternionXyzw(const Vector4d& q_xyzw) {
  Eigen::Quaterniond q(q_xyzw[3], q_xyzw[0], q_xyzw[1], q_xyzw[2]);
  return q.normalized().toRotationMatrix();
}

Vector4d AxisAngleFromRotation(const Matrix3d& rotation) {
  Eigen::AngleAxisd aa(rotation);
  if (aa.angle() < 1e-15) return Vector4d(0, 0, 1, 0);
  Vector3d axis = aa.axis().normalized();
  double angle = aa.angle();
  if (angle > M_PI) {  // Eigen keeps angle in [0, pi] already; guard anyway.
    angle = 2 * M_PI - angle;
    axis = -axis;
  }
  return Vector4d(axis.x(), axis.y(), axis.z(), angle);
}

Matrix3d RotationFromRotationVector(const Vector3d& w) {
  const double theta = w.norm();
  if (theta < 1e-12) return Matrix3d::Identity() + Skew(w);
  return Eigen::AngleAxisd(theta, w / theta).toRotationMatrix();
}

Vector3d RotationVectorFromRotation(const Matrix3d& rotation) {
  Eigen::AngleAxisd aa(rotation);
  return aa.axis() * aa.angle();
}

Matrix3d Skew(const Vector3d& w) {
  Matrix3d s;
  s << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return s;
}

Matrix3d NearestRotation(const Matrix3d& m) {
  Eigen::JacobiSVD<Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Matrix3d d = Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

bool IsRotation(const Matrix3d& m, double tolerance) {
  if (!m.allFinite()) return false;
  const double err = (m.transpose() * m - Matrix3d::Identity()).cwiseAbs().maxCoeff();
  return err <= tolerance && m.determinant() > 0;
}

double RotationAngleBetween(const Matrix3d& a, const Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

}  // namespace sq
