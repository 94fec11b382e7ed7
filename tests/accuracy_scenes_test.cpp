#include "sq/eval/accuracy_scenes.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sq/core/plane.h"
#include "sq/fit/fit_support.h"

namespace sq::accuracy_scenes_test {
namespace {

// The 24 shapes in their documented order, each with a proper rotation, a centre in the 0.2 m cube,
// a camera 0.3-0.5 m away and its view seed 100 seed + k; the report seed gives other poses.
TEST(AccuracyScenes, TheTwentyFourShapesInRandomPoses) {
  const std::vector<AccuracyScene> tune = AccuracyBenchScenes(kAccuracyTuneSeed);
  const std::vector<AccuracyScene> report = AccuracyBenchScenes(kAccuracyReportSeed);
  ASSERT_EQ(tune.size(), 24u);
  ASSERT_EQ(report.size(), 24u);
  const char* shapes[4] = {"box", "cylinder", "ellipsoid", "rounded"};
  for (std::size_t k = 0; k < tune.size(); ++k) {
    const AccuracyScene& sc = tune[k];
    SCOPED_TRACE(sc.name);
    EXPECT_EQ(sc.name, std::string(shapes[k % 4]) + "_" + std::to_string(k / 4));
    EXPECT_EQ(sc.view_seed, 100u + k);
    EXPECT_EQ(report[k].view_seed, 100000u + k);
    EXPECT_EQ(report[k].name, sc.name);
    EXPECT_EQ(report[k].truth.size, sc.truth.size);
    EXPECT_GT((report[k].truth.center - sc.truth.center).norm(), 1e-6);
    EXPECT_NEAR((sc.truth.rotation.transpose() * sc.truth.rotation - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
    EXPECT_NEAR(sc.truth.rotation.determinant(), 1.0, 1e-12);
    EXPECT_LE(sc.truth.center.cwiseAbs().maxCoeff(), 0.1);
    const double distance_m = (sc.camera - sc.truth.center).norm();
    EXPECT_GE(distance_m, 0.3);
    EXPECT_LE(distance_m, 0.5);
  }
  EXPECT_EQ(tune[0].truth.size, Vector3d(0.030, 0.030, 0.030));
  EXPECT_EQ(tune[23].truth.size, Vector3d(0.120, 0.060, 0.080));
  EXPECT_EQ(tune[5].truth.epsilon, Eigen::Vector2d(0.1, 1.0));   // cylinder_1
  EXPECT_EQ(tune[22].truth.epsilon, Eigen::Vector2d(1.0, 1.0));  // ellipsoid_5
  // Deterministic in the seed.
  EXPECT_EQ(AccuracyBenchScenes(kAccuracyTuneSeed)[17].camera, tune[17].camera);
}

// Upright on z = 0 (lowest point on the table), seen looking down 60 degrees from 0.3-0.5 m.
TEST(AccuracyScenes, TableScenesStandOnTheTable) {
  const std::vector<AccuracyScene> random = AccuracyBenchScenes(kAccuracyTuneSeed);
  const std::vector<AccuracyScene> table = AccuracyBenchTableScenes(kAccuracyTuneSeed);
  ASSERT_EQ(table.size(), random.size());
  for (std::size_t k = 0; k < table.size(); ++k) {
    const AccuracyScene& sc = table[k];
    SCOPED_TRACE(sc.name);
    EXPECT_EQ(sc.name, random[k].name);
    EXPECT_EQ(sc.view_seed, random[k].view_seed);
    EXPECT_EQ(sc.truth.size, random[k].truth.size);
    EXPECT_NEAR((sc.truth.rotation.col(2) - Vector3d::UnitZ()).norm(), 0.0, 1e-12);
    EXPECT_NEAR(LowestPointHeight(sc.truth, Plane{}), 0.0, 1e-9);
    const Vector3d to_camera = sc.camera - sc.truth.center;
    EXPECT_GE(to_camera.norm(), 0.3);
    EXPECT_LE(to_camera.norm(), 0.5);
    EXPECT_NEAR(to_camera.z() / to_camera.norm(), std::sin(60.0 * M_PI / 180.0), 1e-12);
  }
}

// The view is MakePartialView of the scene from its camera with its view seed.
TEST(AccuracyScenes, ViewIsThePartialViewWithTheSceneSeed) {
  const AccuracyScene sc = AccuracyBenchScenes(kAccuracyTuneSeed)[13];
  const PartialView view = AccuracyBenchView(sc, 500, 0.002, 0.2);
  PartialViewOptions o;
  o.camera_position = sc.camera;
  o.num_points = 500;
  o.noise_sigma_m = 0.002;
  o.outlier_fraction = 0.2;
  o.seed = sc.view_seed;
  const PartialView direct = MakePartialView(sc.truth, o);
  ASSERT_EQ(view.cloud.size(), 500u);
  EXPECT_EQ(view.cloud.points, direct.cloud.points);
  EXPECT_EQ(view.is_outlier, direct.is_outlier);
  int outliers = 0;
  for (bool b : view.is_outlier) outliers += b ? 1 : 0;
  EXPECT_EQ(outliers, 100);
}

}  // namespace
}  // namespace sq::accuracy_scenes_test
