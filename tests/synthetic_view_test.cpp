#include "sq/eval/synthetic_view.h"

#include <cmath>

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

// Points per unit area with incidence angle in [lo, hi) degrees, relative to the same for [0, 30):
// the area of each band is measured by area samples of the whole sphere.
double RimToCentreDensity(const Superquadric& sphere, const Vector3d& camera, const std::vector<Vector3d>& points,
                          double lo, double hi) {
  auto band = [&](const std::vector<Vector3d>& p, double a, double b) {
    int count = 0;
    for (const Vector3d& q : p) {
      const double cosine = (q - sphere.center).normalized().dot((camera - q).normalized());
      const double angle = std::acos(std::clamp(cosine, -1.0, 1.0)) * 180.0 / M_PI;
      if (cosine > 0.0 && angle >= a && angle < b) ++count;
    }
    return static_cast<double>(count);
  };
  const std::vector<Vector3d> area = SampleSurfaceUniform(sphere, 200000, 11);
  return (band(points, lo, hi) / band(area, lo, hi)) / (band(points, 0.0, 30.0) / band(area, 0.0, 30.0));
}

TEST(ProjectedView, DensityFallsWithIncidenceUnlikeAreaSampling) {
  Superquadric sphere;
  sphere.size = Vector3d(0.04, 0.04, 0.04);
  sphere.epsilon = Eigen::Vector2d(1.0, 1.0);
  sphere.center = Vector3d(0.0, 0.0, 0.4);
  const TrueShape truth = TrueShape::FromSuperquadric(sphere, "sphere");
  PartialViewOptions o;
  o.camera_position = Vector3d::Zero();  // head-on, 0.36 m from the surface
  o.num_points = 3000;
  ProjectedViewOptions p;
  p.target = sphere.center;
  const PartialView projected = MakeProjectedView(truth, o, p);
  const PartialView area = MakePartialView(sphere, o);
  ASSERT_EQ(projected.cloud.size(), 3000u);
  // Hits lie on the exact surface, on the camera's side.
  for (const Vector3d& q : projected.cloud.points) {
    EXPECT_NEAR((q - sphere.center).norm(), 0.04, 1e-6);
    EXPECT_LT(q.z(), 0.4);
  }
  // Density at 60-80 degrees incidence over that at 0-30: per pixel it goes as the cosine ratio
  // (about 0.34 / 0.95), by area it is flat; measured 0.34 and 1.09.
  const double projected_ratio = RimToCentreDensity(sphere, o.camera_position, projected.cloud.points, 60.0, 80.0);
  const double area_ratio = RimToCentreDensity(sphere, o.camera_position, area.cloud.points, 60.0, 80.0);
  EXPECT_GT(projected_ratio, 0.2);
  EXPECT_LT(projected_ratio, 0.45);
  EXPECT_GT(area_ratio, 0.85);
  EXPECT_LT(area_ratio, 1.15);
  // More hits than points, and the camera used looks at the target.
  PinholeCamera camera;
  const auto hits = ProjectedSurfaceHits(truth, o.camera_position, 3000, p, &camera);
  EXPECT_GE(hits.size(), 9000u);
  double u, v, depth;
  ASSERT_TRUE(camera.Project(sphere.center, &u, &v, &depth));
  EXPECT_NEAR(u, 0.5 * camera.width, 1e-9);
  EXPECT_NEAR(depth, 0.4, 1e-12);
  // Deterministic in the seed.
  EXPECT_EQ(MakeProjectedView(truth, o, p).cloud.points[17], projected.cloud.points[17]);
}

// The hits come from the lowest of the doublings that gives min_hits_per_point x min_hits of them
// (its half resolution gives fewer), whatever the share of the image the shape covers.
TEST(ProjectedView, LowestResolutionThatGivesTheHits) {
  TriangleMesh open;  // one square facing the camera: not closed
  open.vertices = {Vector3d(-0.01, -0.01, 0.4), Vector3d(0.01, -0.01, 0.4), Vector3d(0.01, 0.01, 0.4),
                   Vector3d(-0.01, 0.01, 0.4)};
  open.triangles = {{0, 2, 1}, {0, 3, 2}};
  std::vector<TrueShape> shapes = {TrueShape::FromMesh(open, Isometry3d::Identity(), "square", "square")};
  for (const Vector3d& size : {Vector3d(0.04, 0.04, 0.04), Vector3d(0.05, 0.004, 0.004), Vector3d(0.03, 0.02, 0.01)}) {
    Superquadric s;
    s.size = size;
    s.epsilon = Eigen::Vector2d(0.3, 0.7);
    s.rotation = Eigen::AngleAxisd(0.5, Vector3d(1.0, 2.0, 3.0).normalized()).toRotationMatrix();
    s.center = Vector3d(0.0, 0.0, 0.4);
    shapes.push_back(TrueShape::FromSuperquadric(s, "shape"));
  }
  for (const TrueShape& truth : shapes) {
    for (const std::size_t wanted : {100u, 1000u, 3000u}) {
      ProjectedViewOptions p;
      p.target = truth.Centroid();
      PinholeCamera camera;
      const auto hits = ProjectedSurfaceHits(truth, Vector3d::Zero(), wanted, p, &camera);
      const int radius = (camera.width - 2) / 2;
      EXPECT_EQ(radius % p.radius_px, 0);
      if (radius == p.radius_px << p.max_doublings && hits.size() < 3 * wanted) continue;  // the largest
      EXPECT_GE(hits.size(), 3 * wanted) << truth.name() << " " << wanted;
      if (radius == p.radius_px) continue;
      ProjectedViewOptions half = p;
      half.radius_px = radius / 2;
      half.max_doublings = 0;
      EXPECT_LT(ProjectedSurfaceHits(truth, Vector3d::Zero(), wanted, half).size(), 3 * wanted)
          << truth.name() << " " << wanted << " at radius " << radius;
    }
  }
}

TEST(ProjectedView, SelfOcclusionOfAMeshAndOutliers) {
  // Two unit-area squares facing the camera (-z), the nearer one hiding the middle of the farther.
  TriangleMesh mesh;
  auto square = [&](double half, double z) {
    const int base = static_cast<int>(mesh.vertices.size());
    mesh.vertices.push_back(Vector3d(-half, -half, z));
    mesh.vertices.push_back(Vector3d(half, -half, z));
    mesh.vertices.push_back(Vector3d(half, half, z));
    mesh.vertices.push_back(Vector3d(-half, half, z));
    mesh.triangles.push_back({base, base + 2, base + 1});
    mesh.triangles.push_back({base, base + 3, base + 2});
  };
  square(0.02, 0.40);
  square(0.01, 0.38);
  const TrueShape truth = TrueShape::FromMesh(mesh, Isometry3d::Identity(), "squares", "squares");
  PartialViewOptions o;
  o.camera_position = Vector3d::Zero();
  o.num_points = 1000;
  o.outlier_fraction = 0.2;
  ProjectedViewOptions p;
  p.target = Vector3d(0.0, 0.0, 0.4);
  p.up = Vector3d::UnitY();
  const PartialView v = MakeProjectedView(truth, o, p);
  ASSERT_EQ(v.cloud.size(), 1000u);
  int outliers = 0, near = 0, far = 0;
  for (std::size_t i = 0; i < v.cloud.size(); ++i) {
    const Vector3d& q = v.cloud.points[i];
    if (v.is_outlier[i]) {
      ++outliers;
      continue;
    }
    const bool on_near = std::abs(q.z() - 0.38) < 1e-9, on_far = std::abs(q.z() - 0.40) < 1e-9;
    ASSERT_TRUE(on_near || on_far) << q.transpose();
    if (on_near) ++near;
    if (on_far) {
      ++far;
      // Nothing of the far square behind the near one (seen at 0.38 m it covers |x| < 0.01).
      EXPECT_GT(std::max(std::abs(q.x()), std::abs(q.y())), 0.0105 - 1e-9);
    }
  }
  EXPECT_EQ(outliers, 200);
  // Per pixel the near square (solid angle ~ (0.02 / 0.38)^2) against the far one's visible ring
  // ((0.04 / 0.4)^2 - (0.02 / 0.38)^2): 0.00277 / 0.00723 = 0.38 of the far one's hits.
  EXPECT_NEAR(static_cast<double>(near) / far, 0.383, 0.08);
}

}  // namespace
}  // namespace sq::synthetic_view_test
