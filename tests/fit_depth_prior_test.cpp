// The prior for the hidden side of a single view (FitOptions::solve.depth_bound, docs/method.md
// 2.9.2): it holds what the view does not show and gives way where the points show a deeper body:
// an end-on cylinder keeps its length, a noisy face seen head-on stays a slab, an object seen from
// above reaches down to its table.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "sq/core/plane.h"
#include "sq/eval/accuracy_scenes.h"
#include "sq/eval/synthetic_view.h"
#include "sq/fit/fit.h"
#include "sq/fit/fit_support.h"
#include "sq/metrics/metrics.h"

namespace sq::fit_depth_prior_test {
namespace {

// A 3 x 3 x 10 cm cylinder seen 3 and 5 degrees off its axis from 0.4 m: the cap fills the view,
// a strip of side wall goes back 10 cm. With the camera given (and at 5 degrees estimated), the
// fitted length is the true one within 3 mm. Then the report seeds' end-on cylinder_3, whose clean
// view the bound alone held at 51.5 of its 90 mm half-length.
TEST(FitDepthPrior, EndOnCylinderKeepsItsLength) {
  Superquadric truth;
  truth.size = Vector3d(0.015, 0.015, 0.05);
  truth.epsilon = Eigen::Vector2d(0.1, 1.0);
  truth.center = Vector3d(0.02, -0.01, 0.03);
  for (double tilt_deg : {3.0, 5.0}) {
    const double tilt = tilt_deg * M_PI / 180.0;
    PartialViewOptions view;
    view.camera_position = truth.center + 0.4 * Vector3d(std::sin(tilt), 0.0, std::cos(tilt));
    view.seed = 7;
    const PointCloud cloud = MakePartialView(truth, view).cloud;
    for (bool given : {true, false}) {
      if (!given && tilt_deg < 4.0) continue;  // the estimated direction is off by about the tilt
      FitOptions o;
      if (given) o.coverage.viewpoint = view.camera_position;
      auto fit = FitSuperquadric(cloud, o);
      ASSERT_TRUE(fit.ok()) << fit.status().message();
      const Superquadric& m = fit->superquadric;
      const double length_mm = 2e3 * m.size.maxCoeff();
      const double chamfer_mm = 1e3 * SuperquadricChamfer(m, truth, 4000, 20000).symmetric;
      SCOPED_TRACE("tilt " + std::to_string(tilt_deg) + (given ? " given" : " estimated") + ": length " +
                   std::to_string(length_mm) + " mm, Chamfer " + std::to_string(chamfer_mm) + " mm");
      EXPECT_NEAR(length_mm, 100.0, 3.0);
      EXPECT_LT(chamfer_mm, 1.5);
    }
  }
}

TEST(FitDepthPrior, EndOnCylinderOfTheAccuracyBenchIsNotCut) {
  const std::vector<AccuracyScene> scenes = AccuracyBenchScenes(kAccuracyReportSeed);
  const auto it = std::find_if(scenes.begin(), scenes.end(), [](const AccuracyScene& s) { return s.name == "cylinder_3"; });
  ASSERT_NE(it, scenes.end());
  FitOptions o;
  o.coverage.viewpoint = it->camera;
  auto fit = FitSuperquadric(AccuracyBenchView(*it, 1000, 0.0).cloud, o);
  ASSERT_TRUE(fit.ok()) << fit.status().message();
  EXPECT_NEAR(1e3 * fit->superquadric.size.maxCoeff(), 90.0, 2.0);
  EXPECT_LT(1e3 * SuperquadricChamfer(fit->superquadric, it->truth, 4000, 20000).symmetric, 1.0);
}

// A 4 x 4 x 9 cm cylinder seen 2 degrees off its axis from 0.4 m, 10 % outliers uniform in the
// view's padded box, camera not given. The freed fit explains the rim and the side wall, but the
// outliers' loss is most of either cost: compared with it, the bound held the cylinder at 39.6 mm
// (Chamfer 14.3 mm); without it (the points off both surfaces left out) the freed fit wins,
// 76.5 mm long (the sizes' bound, 2 object scales, stops it short of 90), Chamfer 1.7 mm.
TEST(FitDepthPrior, EndOnCylinderWithOutliersIsFreed) {
  Superquadric truth;
  truth.size = Vector3d(0.02, 0.02, 0.045);
  truth.epsilon = Eigen::Vector2d(0.1, 1.0);
  truth.center = Vector3d(-0.01, 0.02, 0.04);
  const double tilt = 2.0 * M_PI / 180.0;
  PartialViewOptions view;
  view.camera_position = truth.center + 0.4 * Vector3d(0.0, std::sin(tilt), std::cos(tilt));
  view.outlier_fraction = 0.1;
  view.seed = 1;
  const PointCloud cloud = MakePartialView(truth, view).cloud;
  auto fit = FitSuperquadric(cloud, FitOptions{});
  ASSERT_TRUE(fit.ok()) << fit.status().message();
  const Superquadric& m = fit->superquadric;
  const double length_mm = 2e3 * m.size.maxCoeff();
  const double chamfer_mm = 1e3 * SuperquadricChamfer(m, truth, 4000, 20000).symmetric;
  SCOPED_TRACE("length " + std::to_string(length_mm) + " mm, Chamfer " + std::to_string(chamfer_mm) + " mm");
  EXPECT_EQ(fit->viewpoint_source, "estimated");
  EXPECT_GT(length_mm, 70.0);
  EXPECT_LT(length_mm, 92.0);
  EXPECT_LT(chamfer_mm, 2.5);
}

// A disc 90 x 80 mm across and 5.4 mm thick, seen 45 degrees off its face from 0.4 m with 2 mm of
// noise, the camera given along the face's normal (45 degrees off the true one, as an estimate
// that looks along a flat patch's normal places it). Seen from there the disc is a face head-on:
// its depth is the prior's. The fit with the bound lifted halves the fe1 cost by growing the
// thickness (the residual of noise on a face falls as the axis across it grows), but the points
// lie no nearer to the grown surface; with the evidence judged in distance every fit stays a
// slab. Judged in fe1, two of these twelve views were fitted 158 and 167 mm deep (Chamfer 38 and
// 41 mm).
TEST(FitDepthPrior, FaceOnDiscWithNoiseDoesNotRunAway) {
  for (int seed = 1; seed <= 12; ++seed) {
    Superquadric truth;
    truth.size = Vector3d(0.045, 0.04, 0.0027);
    truth.epsilon = Eigen::Vector2d(0.1, 1.0);
    truth.rotation = Eigen::AngleAxisd(0.3 * seed, Vector3d(1.0, 2.0, 3.0).normalized()).toRotationMatrix();
    truth.center = Vector3d(0.01, -0.02, 0.03);
    const Vector3d normal = truth.rotation.col(2), across = truth.rotation.col(0);
    const double off = 45.0 * M_PI / 180.0;
    PartialViewOptions view;
    view.camera_position = truth.center + 0.4 * (std::cos(off) * normal + std::sin(off) * across);
    view.noise_sigma_m = 0.002;
    view.seed = static_cast<std::uint64_t>(seed);
    const PointCloud cloud = MakePartialView(truth, view).cloud;
    FitOptions o;
    o.coverage.viewpoint = truth.center + 0.4 * normal;
    auto fit = FitSuperquadric(cloud, o);
    ASSERT_TRUE(fit.ok()) << fit.status().message();
    const Superquadric& m = fit->superquadric;
    const double depth_mm = 2e3 * SupportFunction(m.size, m.epsilon, m.rotation.transpose() * normal);
    const double chamfer_mm = 1e3 * SuperquadricChamfer(m, truth, 4000, 20000).symmetric;
    SCOPED_TRACE("seed " + std::to_string(seed) + ": depth along the given view " + std::to_string(depth_mm) +
                 " mm, Chamfer " + std::to_string(chamfer_mm) + " mm");
    EXPECT_LT(depth_mm, 25.0);
    EXPECT_LT(chamfer_mm, 6.0);
  }
}

// A box 6 x 4 x 10 cm standing on the table z = 0, seen 80 degrees from above: the top face and a
// sliver of the sides. With the table given (and no camera) the model reaches down to it and is
// as tall as the box; the depth prior does not hold it up.
TEST(FitDepthPrior, TopDownViewOfAnObjectOnATableReachesTheTable) {
  Superquadric truth;
  truth.size = Vector3d(0.03, 0.02, 0.05);
  truth.epsilon = Eigen::Vector2d(0.2, 0.2);
  truth.rotation = Eigen::AngleAxisd(0.4, Vector3d::UnitZ()).toRotationMatrix();
  truth.center = Vector3d(0.05, 0.02, 0.05);
  const double elevation = 80.0 * M_PI / 180.0;
  PartialViewOptions view;
  view.camera_position = truth.center + 0.4 * Vector3d(std::cos(elevation), 0.0, std::sin(elevation));
  view.seed = 3;
  const PointCloud cloud = MakePartialView(truth, view).cloud;
  FitOptions o;
  o.support.plane = Plane{};
  auto fit = FitSuperquadric(cloud, o);
  ASSERT_TRUE(fit.ok()) << fit.status().message();
  const Superquadric& m = fit->superquadric;
  const double lowest_mm = 1e3 * LowestPointHeight(m, Plane{});
  const double chamfer_mm = 1e3 * SuperquadricChamfer(m, truth, 4000, 20000).symmetric;
  SCOPED_TRACE("lowest point " + std::to_string(lowest_mm) + " mm above the table, Chamfer " +
               std::to_string(chamfer_mm) + " mm, source " + fit->viewpoint_source);
  EXPECT_EQ(fit->viewpoint_source, "estimated");
  EXPECT_NEAR(lowest_mm, 0.0, 1.0);
  EXPECT_NEAR(1e3 * (m.center.z() + m.size.maxCoeff()), 100.0, 3.0);  // the top, as the box's
  EXPECT_LT(chamfer_mm, 1.5);
}

}  // namespace
}  // namespace sq::fit_depth_prior_test
