// The support function of a superquadric (sq/fit/fit_support.h) against dense surface samples, its
// derivatives against finite differences, and the support-plane constraint of the fit on a view
// from above of a box standing on a table.
#include <cmath>

#include <gtest/gtest.h>

#include "sq/core/geometry.h"
#include "sq/eval/synthetic_view.h"
#include "sq/fit/fit.h"
#include "sq/fit/fit_support.h"

namespace sq::fit_support_test {
namespace {

Superquadric Shape(Vector3d size, double e1, double e2) {
  Superquadric s;
  s.size = size;
  s.epsilon = Eigen::Vector2d(e1, e2);
  return s;
}

TEST(SupportFunction, MatchesTheMaximumOverDenseSurfaceSamples) {
  const Vector3d size(0.05, 0.03, 0.02);
  // Boxes, cylinders, ellipsoids, rounded boxes, pinched shapes and exponents near 2.
  const double eps[][2] = {{0.1, 0.1}, {0.1, 1.0}, {1.0, 1.0}, {0.5, 0.5}, {1.5, 0.3}, {1.9, 1.9}, {0.3, 1.95}};
  Eigen::Matrix<double, 3, 7> dirs;
  dirs << 1, 0, 0, 1, 1, -0.3, 0.2,  //
      0, 1, 0, 1, -2, 0.7, 0.1,      //
      0, 0, 1, 1, 0.5, -0.9, -1.0;
  for (const auto& e : eps) {
    const Superquadric s = Shape(size, e[0], e[1]);
    const std::vector<Vector3d> samples = SampleSurfaceUniform(s, 100000, 3);
    for (int k = 0; k < dirs.cols(); ++k) {
      const Vector3d u = dirs.col(k).normalized();
      double best = -1.0;
      for (const Vector3d& p : samples) best = std::max(best, u.dot(p));
      const double h = SupportFunction(s.size, s.epsilon, u);
      // Samples never exceed the support value, and the densest reach it within 0.5 mm.
      EXPECT_LE(best, h + 1e-9) << e[0] << " " << e[1] << " dir " << k;
      EXPECT_GT(best, h - 5e-4) << e[0] << " " << e[1] << " dir " << k;
    }
  }
}

TEST(SupportFunction, KnownClosedForms) {
  const Vector3d a(0.05, 0.03, 0.02);
  const Vector3d u = Vector3d(0.3, -0.5, 0.8).normalized();
  // Ellipsoid: |diag(a) u|; box (e -> 0): sum |a_i u_i|.
  EXPECT_NEAR(SupportFunction(a, Eigen::Vector2d(1.0, 1.0), u), a.cwiseProduct(u).norm(), 1e-12);
  EXPECT_NEAR(SupportFunction(a, Eigen::Vector2d(1e-9, 1e-9), u), a.cwiseProduct(u).cwiseAbs().sum(), 1e-9);
}

TEST(SupportFunction, GradientMatchesFiniteDifferences) {
  Plane plane;
  plane.normal = Vector3d(0.2, -0.3, 0.9).normalized();
  plane.offset = 0.1;
  const double eps[][2] = {{0.1, 0.1}, {1.0, 1.0}, {0.5, 1.5}, {1.8, 0.3}};
  for (const auto& e : eps) {
    FitVector x;
    x << 0.5, 0.3, 0.2, e[0], e[1], 0.1, -0.2, 0.3, 0.4, -0.7, 1.1;
    FitJacobianRow g;
    LowestPointHeight(x, plane, &g);
    for (int i = 0; i < kFitParameterCount; ++i) {
      const double step = 1e-6;
      FitVector xp = x, xm = x;
      xp[i] += step;
      xm[i] -= step;
      const double fd = (LowestPointHeight(xp, plane, nullptr) - LowestPointHeight(xm, plane, nullptr)) / (2 * step);
      EXPECT_NEAR(g[i], fd, 1e-6 * std::max(1.0, std::abs(fd))) << "parameter " << i << " e " << e[0] << " " << e[1];
    }
  }
}

// A flat 9 x 6 x 4 cm (rounded) box standing on the table z = 0, seen from 0.4 m above and in front,
// looking down 60 degrees (the iCub's view of a table top): only the top and the front faces.
struct TableScene {
  Superquadric truth;
  PointCloud cloud;
  Plane table;
};

TableScene MakeTableScene(double e = 0.1, double noise = 0.001) {
  TableScene s;
  s.truth = Shape(Vector3d(0.045, 0.03, 0.02), e, e);
  s.truth.rotation = RotationFromRpy(Vector3d(0.0, 0.0, 0.4));
  s.truth.center = Vector3d(0.3, -0.1, 0.02);
  PartialViewOptions v;
  const double down = 60.0 * M_PI / 180.0;
  v.camera_position = s.truth.center + 0.4 * Vector3d(-std::cos(down), 0.0, std::sin(down));
  v.num_points = 1500;
  v.noise_sigma_m = noise;
  v.seed = 5;
  s.cloud = MakePartialView(s.truth, v).cloud;
  return s;
}

TEST(FitSupportPlane, KeepsTheModelAboveTheTable) {
  // A rounded box (e = 0.3) with 1 mm noise, fitted without the size prior: the case where the
  // free fit grows its hidden bottom 3 cm through the table (the sponge of the iCub scenes).
  const TableScene scene = MakeTableScene(0.3, 0.001);
  for (FitSolver solver : {FitSolver::kLm, FitSolver::kCeres, FitSolver::kIpopt}) {
    FitOptions o;
    o.solve.solver = solver;
    o.size_prior.weight = 0.0;
    o.denoise.neighbours = 0;  // denoised, this free fit stays above the table on its own
    o.coverage.estimate = false;  // so does it with the estimated camera's depth bound
    auto free_fit = FitSuperquadric(scene.cloud, o);
    ASSERT_TRUE(free_fit.ok()) << free_fit.status().message();
    // Without the plane the hidden bottom grows through the table (the test can fail).
    EXPECT_LT(LowestPointHeight(free_fit->superquadric, scene.table), -0.005) << FitSolverName(solver);

    o.support.plane = scene.table;
    auto fit = FitSuperquadric(scene.cloud, o);
    ASSERT_TRUE(fit.ok()) << fit.status().message();
    const Superquadric& m = fit->superquadric;
    EXPECT_NEAR(LowestPointHeight(m, scene.table), 0.0, 0.002) << FitSolverName(solver);
    EXPECT_NEAR(fit->lowest_point_height, LowestPointHeight(m, scene.table), 1e-12);
    // The height: the support extent along the normal, top to bottom, halved.
    const Vector3d n = scene.table.normal;
    const double height = 0.5 * (SupportFunction(m.size, m.epsilon, m.rotation.transpose() * n) +
                                 SupportFunction(m.size, m.epsilon, -(m.rotation.transpose() * n)));
    EXPECT_NEAR(height, 0.02, 0.003) << FitSolverName(solver);
  }
}

}  // namespace
}  // namespace sq::fit_support_test
