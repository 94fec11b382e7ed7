// The fit without a camera on views whose viewing side is hard to tell from the points
// (docs/method.md 2.9.1): an end-on cylinder and a flat box seen face-on with noise; pinched
// shapes and a tall box seen from above (2.6, 2.9.2).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "sq/eval/synthetic_view.h"
#include "sq/fit/fit.h"
#include "sq/metrics/metrics.h"

namespace sq::fit_view_estimate_test {
namespace {

struct Case {
  Superquadric truth;
  Vector3d camera;
  double noise = 0.0;
  std::uint64_t seed = 1;
};

FitResult FitWithout(const Case& c, double* chamfer_mm, double* view_error_deg = nullptr) {
  PartialViewOptions view;
  view.camera_position = c.camera;
  view.noise_sigma_m = c.noise;
  view.seed = c.seed;
  const PointCloud cloud = MakePartialView(c.truth, view).cloud;
  auto fit = FitSuperquadric(cloud, FitOptions{});
  EXPECT_TRUE(fit.ok()) << fit.status().message();
  if (!fit.ok()) return {};
  *chamfer_mm = 1e3 * SuperquadricChamfer(fit->superquadric, c.truth, 4000, 20000).symmetric;
  if (view_error_deg != nullptr && fit->viewpoint.has_value()) {
    Vector3d centroid = Vector3d::Zero();
    for (const Vector3d& p : cloud.points) centroid += p;
    centroid /= static_cast<double>(cloud.size());
    const double cosine = (*fit->viewpoint - centroid).normalized().dot((c.camera - centroid).normalized());
    *view_error_deg = std::acos(std::clamp(cosine, -1.0, 1.0)) * 180.0 / M_PI;
  }
  return *fit;
}

// A 3 x 3 x 10 cm cylinder seen 3-4 degrees off its axis from 0.4 m, no camera given: the cap and
// a strip of side wall that goes back the whole length; the fitted length is the true one. (Seen
// exactly along the axis perspective hides the wall, and no view shows the length.)
TEST(FitViewEstimate, EndOnCylinderWithoutCameraKeepsItsLength) {
  Case c;
  c.truth.size = Vector3d(0.015, 0.015, 0.05);
  c.truth.epsilon = Eigen::Vector2d(0.1, 1.0);
  c.truth.rotation = Eigen::AngleAxisd(0.7, Vector3d(1.0, 2.0, 0.5).normalized()).toRotationMatrix();
  c.truth.center = Vector3d(0.02, -0.01, 0.03);
  for (double tilt_deg : {3.0, 4.0}) {
    const double tilt = tilt_deg * M_PI / 180.0;
    c.camera = c.truth.center + c.truth.rotation * (0.4 * Vector3d(std::sin(tilt), 0.0, std::cos(tilt)));
    double chamfer_mm = 0.0, view_deg = -1.0;
    const FitResult fit = FitWithout(c, &chamfer_mm, &view_deg);
    const Vector3d& a = fit.superquadric.size;
    std::printf("tilt %.0f: sizes %.1f %.1f %.1f mm, Chamfer %.2f mm, view off %.1f deg\n", tilt_deg, 1e3 * a.x(),
                1e3 * a.y(), 1e3 * a.z(), chamfer_mm, view_deg);
    EXPECT_NEAR(2e3 * a.maxCoeff(), 100.0, 5.0) << "tilt " << tilt_deg;
    EXPECT_LT(chamfer_mm, 3.0) << "tilt " << tilt_deg;
  }
}

// A box 80 x 60 x 15 mm seen face-on (0 and 5 degrees off its thin axis) from 0.4 m with 2 mm
// noise, no camera given: the view shows no depth, and the hidden-depth prior decides (no deeper
// than the visible side, docs/method.md 2.9.2): the model is a thin slab on the visible face, no
// thicker than the box.
TEST(FitViewEstimate, FlatBoxFaceOnWithNoiseWithoutCameraStaysThin) {
  Case c;
  c.truth.size = Vector3d(0.04, 0.03, 0.0075);
  c.truth.epsilon = Eigen::Vector2d(0.1, 0.1);
  c.truth.rotation = Eigen::AngleAxisd(-0.5, Vector3d(0.3, 1.0, 0.2).normalized()).toRotationMatrix();
  c.truth.center = Vector3d(-0.03, 0.02, 0.01);
  c.noise = 0.002;
  for (double tilt_deg : {0.0, 5.0}) {
    for (std::uint64_t seed : {1, 2, 3}) {
      const double tilt = tilt_deg * M_PI / 180.0;
      c.seed = seed;
      c.camera = c.truth.center + c.truth.rotation * (0.4 * Vector3d(std::sin(tilt), 0.0, std::cos(tilt)));
      double chamfer_mm = 0.0;
      const FitResult fit = FitWithout(c, &chamfer_mm);
      const Superquadric& m = fit.superquadric;
      // The model's semi-axis closest to the box's thin axis.
      const Vector3d axis = m.rotation.transpose() * (c.truth.rotation * Vector3d::UnitZ());
      int thin = 0;
      axis.cwiseAbs().maxCoeff(&thin);
      const Vector3d& a = m.size;
      const double t_mm = 2e3 * a[thin];
      SCOPED_TRACE("tilt " + std::to_string(tilt_deg) + " seed " + std::to_string(seed) + ": thickness " +
                   std::to_string(t_mm) + " mm, Chamfer " + std::to_string(chamfer_mm) + " mm");
      EXPECT_LT(t_mm, 19.0);
      EXPECT_LT(chamfer_mm, 6.0);
    }
  }
}

}  // namespace
}  // namespace sq::fit_view_estimate_test

// Pinched shapes (an exponent above 1) and the pinched candidate starts
// (FitOptions::candidates.pinched_start, docs/method.md 2.6), and a tall box seen from above
// without a table (docs/method.md 2.9.2).
namespace sq::fit_pinched_test {
namespace {

struct View {
  Superquadric truth;
  Vector3d camera;
  double noise = 0.0;
};

// The options with the pinched starts on (off by default).
FitOptions PinchedStarts() {
  FitOptions o;
  o.candidates.pinched_start = 1.5;
  return o;
}

// The fit of `v` with `options` (camera not given) and its full-surface Chamfer [mm].
double ChamferMm(const View& v, const FitOptions& options, Superquadric* fitted = nullptr) {
  PartialViewOptions view;
  view.camera_position = v.camera;
  view.noise_sigma_m = v.noise;
  view.seed = 7;
  const PointCloud cloud = MakePartialView(v.truth, view).cloud;
  const auto fit = FitSuperquadric(cloud, options);
  EXPECT_TRUE(fit.ok()) << fit.status().message();
  if (!fit.ok()) return 1e3;
  if (fitted != nullptr) *fitted = fit->superquadric;
  return 1e3 * SuperquadricChamfer(fit->superquadric, v.truth, 4000, 20000).symmetric;
}

// A star-like section (e2 = 1.5) with unequal sizes, upright, seen 30 degrees from above.
View PinchedView() {
  View v;
  v.truth.size = Vector3d(0.016, 0.024, 0.038);
  v.truth.epsilon = Eigen::Vector2d(0.6, 1.5);
  const double elevation = 30.0 * M_PI / 180.0, azimuth = 0.0;
  v.truth.rotation = Eigen::AngleAxisd(0.4, Vector3d(0.0, 1.0, 1.0).normalized()).toRotationMatrix();
  v.truth.center = Vector3d(0.02, -0.01, 0.038);
  v.camera = v.truth.center + 0.4 * Vector3d(std::cos(elevation) * std::cos(azimuth),
                                             std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
  return v;
}

TEST(FitPinched, PinchedShapeKeepsItsExponent) {
  const View v = PinchedView();
  Superquadric fitted;
  const double c = ChamferMm(v, PinchedStarts(), &fitted);
  std::printf("pinched e = (0.6, 1.5): Chamfer %.2f mm (fitted e %.2f %.2f)\n", c, fitted.epsilon[0], fitted.epsilon[1]);
  EXPECT_LT(c, 0.6);
  EXPECT_NEAR(fitted.epsilon[1], 1.5, 0.05);
}

TEST(FitPinched, PinchedStartKeepsABox) {
  View v;
  v.truth.size = Vector3d(0.03, 0.02, 0.015);
  v.truth.epsilon = Eigen::Vector2d(0.1, 0.1);
  v.truth.rotation = Eigen::AngleAxisd(0.4, Vector3d(0.3, 1.0, 0.2).normalized()).toRotationMatrix();
  v.truth.center = Vector3d(0.0, 0.0, 0.0);
  v.camera = Vector3d(0.25, -0.2, 0.2);
  Superquadric fitted;
  const double c = ChamferMm(v, PinchedStarts(), &fitted);
  std::printf("box: Chamfer %.2f mm, fitted e %.2f %.2f\n", c, fitted.epsilon[0], fitted.epsilon[1]);
  EXPECT_LT(c, 1.0);
  EXPECT_LT(fitted.epsilon.maxCoeff(), 0.5);
}

// A 40 x 40 x 120 mm box standing upright, seen 80 degrees from above, no table: the near wall is
// seen to the bottom, and the height comes out of the points.
TEST(FitPinched, TallBoxFromAboveWithoutTableKeepsItsHeight) {
  View v;
  v.truth.size = Vector3d(0.02, 0.02, 0.06);
  v.truth.epsilon = Eigen::Vector2d(0.1, 0.1);
  v.truth.center = Vector3d(0.0, 0.0, 0.06);
  const double elevation = 80.0 * M_PI / 180.0, azimuth = 0.5;
  v.camera = v.truth.center + 0.4 * Vector3d(std::cos(elevation) * std::cos(azimuth),
                                             std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
  Superquadric fitted;
  const double c = ChamferMm(v, FitOptions{}, &fitted);
  const double height_mm = 2e3 * fitted.size.maxCoeff();
  std::printf("40 x 40 x 120 mm box from 80 degrees: Chamfer %.2f mm, height %.1f mm\n", c, height_mm);
  EXPECT_NEAR(height_mm, 120.0, 3.0);
  EXPECT_LT(c, 1.0);
}

}  // namespace
}  // namespace sq::fit_pinched_test
