#include "sq/core/superquadric.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "sq/metrics/metrics.h"

namespace sq::superquadric_test {
namespace {

struct Shape {
  Vector3d size;
  Eigen::Vector2d eps;
};

const Shape kShapes[] = {
    {{0.05, 0.03, 0.08}, {1.0, 1.0}},   // ellipsoid
    {{0.04, 0.04, 0.10}, {0.1, 1.0}},   // cylinder
    {{0.06, 0.02, 0.05}, {0.2, 0.3}},   // rounded box
    {{0.03, 0.05, 0.04}, {1.6, 0.5}},   // pinched
    {{0.02, 0.07, 0.03}, {0.6, 1.8}},
};

TEST(InsideOutside, KnownValues) {
  const Vector3d a(1, 2, 3);
  const Eigen::Vector2d e(1, 1);
  EXPECT_NEAR(InsideOutside(a, e, Vector3d(1, 0, 0)), 1.0, 1e-12);
  EXPECT_NEAR(InsideOutside(a, e, Vector3d(0, 2, 0)), 1.0, 1e-12);
  EXPECT_NEAR(InsideOutside(a, e, Vector3d(0, 0, 3)), 1.0, 1e-12);
  EXPECT_NEAR(InsideOutside(a, e, Vector3d(0.5, 1, 1.5)), 0.75, 1e-12);  // ellipsoid: sum of squares
  // A near-box: the corner direction lies almost on the surface at (a1, a2, a3).
  EXPECT_NEAR(InsideOutside(a, Eigen::Vector2d(0.02, 0.02), Vector3d(0.99, 1.98, 2.97)), 1.0, 0.1);
  EXPECT_LT(InsideOutside(a, e, Vector3d(0, 0, 0)), 1e-300);
}

TEST(InsideOutside, HomogeneousAlongRays) {
  for (const auto& s : kShapes) {
    const Vector3d p(0.013, -0.021, 0.017);
    const double f1 = InsideOutside(s.size, s.eps, p);
    const double f2 = InsideOutside(s.size, s.eps, 1.7 * p);
    EXPECT_NEAR(f2, std::pow(1.7, 2.0 / s.eps[0]) * f1, 1e-9 * f2);
    const Vector3d on = RadialSurfacePoint(s.size, s.eps, p);
    EXPECT_NEAR(InsideOutside(s.size, s.eps, on), 1.0, 1e-12);
    EXPECT_NEAR(RadialDistance(s.size, s.eps, on), 0.0, 1e-12);
    EXPECT_NEAR(RadialDistance(s.size, s.eps, 1.5 * on), 0.5 * on.norm(), 1e-12);
  }
}

// Every analytic derivative against central finite differences, at random points including ones
// on the coordinate planes (where |x|^p has its kinks).
TEST(InsideOutside, DerivativesMatchFiniteDifferences) {
  std::mt19937 rng(3);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> radial(0.6, 1.6);
  for (const auto& s : kShapes) {
    for (int trial = 0; trial < 60; ++trial) {
      // Points around the surface (0.6 to 1.6 times the radial surface point), where fitting and
      // grasping evaluate F; every tenth on a coordinate plane, where |x|^p has its kink.
      Vector3d dir(n01(rng), n01(rng), n01(rng));
      if (trial % 10 == 0) dir.x() = 0.0;
      if (trial % 10 == 1) dir.y() = 0.0;
      const Vector3d p = radial(rng) * RadialSurfacePoint(s.size, s.eps, dir);
      const auto d = InsideOutsideWithDerivatives(s.size, s.eps, p);
      ASSERT_NEAR(d.value, InsideOutside(s.size, s.eps, p), 1e-12 * std::max(1.0, d.value));
      const double scale = std::max(1.0, d.value);
      auto check = [&](double analytic, auto f_of_h, double h, const char* what, int k) {
        const double numeric = (f_of_h(h) - f_of_h(-h)) / (2 * h);
        EXPECT_NEAR(analytic, numeric, 2e-5 * std::max(scale, std::abs(numeric)))
            << what << "[" << k << "] at " << p.transpose() << " size " << s.size.transpose() << " eps "
            << s.eps.transpose();
      };
      for (int k = 0; k < 3; ++k) {
        if (std::abs(p[k]) < 1e-6) continue;  // finite differences straddle the kink
        check(d.d_point[k], [&](double h) { Vector3d q = p; q[k] += h; return InsideOutside(s.size, s.eps, q); },
              1e-8, "d_point", k);
        check(d.d_size[k], [&](double h) { Vector3d a = s.size; a[k] += h; return InsideOutside(a, s.eps, p); },
              1e-8, "d_size", k);
      }
      for (int k = 0; k < 2; ++k)
        check(d.d_epsilon[k], [&](double h) { Eigen::Vector2d e = s.eps; e[k] += h; return InsideOutside(s.size, e, p); },
              1e-6, "d_epsilon", k);
    }
  }
}

TEST(Superquadric, VolumeMatchesClosedForms) {
  Superquadric s;
  s.size = Vector3d(0.1, 0.2, 0.3);
  EXPECT_NEAR(s.Volume(), 4.0 / 3.0 * M_PI * 0.006, 1e-12);  // ellipsoid
  s.epsilon = Eigen::Vector2d(1e-3, 1.0);
  EXPECT_NEAR(s.Volume(), M_PI * 0.1 * 0.2 * 2 * 0.3, 1e-3 * s.Volume());  // elliptic cylinder
}

TEST(Superquadric, MeshIsClosedAndOnTheSurface) {
  for (const auto& shape : kShapes) {
    Superquadric s;
    s.size = shape.size;
    s.epsilon = shape.eps;
    s.center = Vector3d(0.3, -0.1, 0.5);
    s.rotation = RotationFromRpy(Vector3d(0.3, -0.5, 1.2));
    const TriangleMesh mesh = MeshSuperquadric(s, 16);
    EXPECT_EQ(mesh.triangles.size(), 12u * 16 * 16);
    for (const auto& v : mesh.vertices) EXPECT_NEAR(InsideOutside(s, v), 1.0, 1e-9);
    // Divergence theorem: the enclosed volume of the outward mesh approaches the exact volume.
    double volume = 0.0;
    for (const auto& t : mesh.triangles)
      volume += (mesh.vertices[t[0]] - s.center).dot((mesh.vertices[t[1]] - s.center).cross(mesh.vertices[t[2]] - s.center)) / 6.0;
    EXPECT_NEAR(volume, s.Volume(), 0.03 * s.Volume());
  }
}

TEST(Superquadric, UniformSamplesLieOnTheSurfaceAndCoverIt) {
  Superquadric s;
  s.size = Vector3d(0.05, 0.05, 0.05);  // a sphere: samples must be spread evenly
  const auto pts = SampleSurfaceUniform(s, 20000, 5);
  ASSERT_EQ(pts.size(), 20000u);
  int upper = 0;
  for (const auto& p : pts) {
    EXPECT_NEAR(p.norm(), 0.05, 1e-9);
    if (p.z() > 0.025) ++upper;  // a spherical cap of height r/2 holds a quarter of the area
  }
  EXPECT_NEAR(upper / 20000.0, 0.25, 0.015);
  // The same seed gives the same points.
  EXPECT_EQ(SampleSurfaceUniform(s, 10, 5)[3], pts[3]);
}

TEST(Metrics, ChamferOfShiftedSphere) {
  Superquadric a, b;
  a.size = b.size = Vector3d(0.04, 0.04, 0.04);
  b.center = Vector3d(0.002, 0, 0);
  const double same = SuperquadricChamfer(a, a).symmetric;
  const double shifted = SuperquadricChamfer(a, b).symmetric;
  EXPECT_LT(same, 0.0003);  // sampling floor
  EXPECT_GT(shifted, 0.0009);  // a 2 mm shift: mean distance about 1 mm
  EXPECT_LT(shifted, 0.0015);
}

}  // namespace
}  // namespace sq::superquadric_test
