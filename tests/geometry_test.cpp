#include "sq/core/geometry.h"

#include <gtest/gtest.h>

namespace sq::geometry_test {
namespace {

TEST(Geometry, RpyRoundTripAndConvention) {
  const Vector3d rpy(0.3, -0.7, 2.1);
  const Matrix3d r = RotationFromRpy(rpy);
  const Matrix3d expected = (Eigen::AngleAxisd(2.1, Vector3d::UnitZ()) * Eigen::AngleAxisd(-0.7, Vector3d::UnitY()) *
                             Eigen::AngleAxisd(0.3, Vector3d::UnitX())).toRotationMatrix();
  EXPECT_TRUE(r.isApprox(expected, 1e-12));
  EXPECT_TRUE(RpyFromRotation(r).isApprox(rpy, 1e-12));
  // Gimbal lock still gives a representation of the same rotation.
  const Matrix3d locked = RotationFromRpy(Vector3d(0.4, M_PI / 2, 0.9));
  EXPECT_TRUE(RotationFromRpy(RpyFromRotation(locked)).isApprox(locked, 1e-9));
}

TEST(Geometry, QuaternionAndAxisAngle) {
  const Matrix3d r = RotationFromRpy(Vector3d(1.0, 0.2, -2.5));
  const Vector4d q = QuaternionXyzwFromRotation(r);
  EXPECT_GE(q[3], 0.0);
  EXPECT_TRUE(RotationFromQuaternionXyzw(q).isApprox(r, 1e-12));
  const Vector4d aa = AxisAngleFromRotation(r);
  EXPECT_NEAR(aa.head<3>().norm(), 1.0, 1e-12);
  EXPECT_TRUE(Eigen::AngleAxisd(aa[3], aa.head<3>()).toRotationMatrix().isApprox(r, 1e-12));
  EXPECT_TRUE(RotationFromRotationVector(RotationVectorFromRotation(r)).isApprox(r, 1e-12));
  EXPECT_EQ(AxisAngleFromRotation(Matrix3d::Identity()), Vector4d(0, 0, 1, 0));
}

TEST(Geometry, NearestRotation) {
  Matrix3d m = RotationFromRpy(Vector3d(0.1, 0.2, 0.3));
  m(0, 1) += 1e-3;
  const Matrix3d r = NearestRotation(m);
  EXPECT_TRUE(IsRotation(r, 1e-12));
  EXPECT_FALSE(IsRotation(m, 1e-6));
  EXPECT_FALSE(IsRotation(-Matrix3d::Identity()));
  EXPECT_NEAR(RotationAngleBetween(Matrix3d::Identity(), RotationFromRpy(Vector3d(0, 0, 0.5))), 0.5, 1e-12);
}

}  // namespace
}  // namespace sq::geometry_test
