#include "sq/eval/synthetic_view.h"

#include <gtest/gtest.h>

namespace sq::synthetic_view_test {
namespace {

TEST(PartialView, OnlyTheSideFacingTheCameraWithOutliers) {
  Superquadric truth;
  truth.size = Vector3d(0.03, 0.04, 0.06);
  truth.epsilon = Eigen::Vector2d(0.3, 0.8);
  truth.center = Vector3d(0.1, 0.0, 0.5);
  PartialViewOptions o;
  o.camera_position = Vector3d(0.1, 0.0, 0.1);  // looking along +z at the object
  o.num_points = 1000;
  o.outlier_fraction = 0.1;
  const PartialView v = MakePartialView(truth, o);
  ASSERT_EQ(v.cloud.size(), 1000u);
  int outliers = 0;
  for (std::size_t i = 0; i < v.cloud.size(); ++i) {
    if (v.is_outlier[i]) {
      ++outliers;
      continue;
    }
    EXPECT_NEAR(InsideOutside(truth, v.cloud.points[i]), 1.0, 1e-6);
    EXPECT_LT(v.cloud.points[i].z(), truth.center.z() + 1e-9);  // the near half only
  }
  EXPECT_EQ(outliers, 100);
  // Deterministic in the seed.
  EXPECT_EQ(MakePartialView(truth, o).cloud.points[17], v.cloud.points[17]);
}

}  // namespace
}  // namespace sq::synthetic_view_test
