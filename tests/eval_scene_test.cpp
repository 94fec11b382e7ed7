// Benchmark scenes: ray casting with real occlusion, the object standing on the table, determinism.
#include <gtest/gtest.h>

#include <set>

#include "sq/eval/raycast.h"
#include "sq/eval/scene.h"

namespace sq::eval_scene_test {
namespace {

TriangleMesh Box(const Vector3d& lo, const Vector3d& hi) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  return m;
}

// Outward normal direction of triangle t, rounded to an axis (the faces of an axis-aligned box).
int FaceOf(const TriangleMesh& m, int t) {
  const auto& tri = m.triangles[t];
  const Vector3d n = (m.vertices[tri[1]] - m.vertices[tri[0]]).cross(m.vertices[tri[2]] - m.vertices[tri[0]]);
  int axis;
  n.cwiseAbs().maxCoeff(&axis);
  return 2 * axis + (n[axis] > 0);
}

TEST(Raycast, ACubeShowsAtMostThreeFaces) {
  const TriangleMesh cube = Box(Vector3d(-0.05, -0.05, -0.05), Vector3d(0.05, 0.05, 0.05));
  for (const Vector3d& eye : {Vector3d(0.4, 0.3, 0.5), Vector3d(0.0, 0.0, 0.5), Vector3d(-0.3, 0.5, -0.2)}) {
    const PinholeCamera cam = PinholeCamera::LookAt(eye, Vector3d::Zero(), Vector3d::UnitZ(), PinholeCamera{});
    std::set<int> faces;
    int hits = 0;
    for (const RayHit& h : RaycastMesh(cube, cam)) {
      if (h.triangle < 0) continue;
      ++hits;
      faces.insert(FaceOf(cube, h.triangle));
      // Every visible face points towards the camera.
    }
    EXPECT_GT(hits, 100);
    EXPECT_LE(faces.size(), 3u);
    for (int f : faces) {
      const int axis = f / 2;
      const double sign = (f % 2) ? 1.0 : -1.0;
      EXPECT_GT(sign * eye[axis], 0.05) << "a face turned away from the camera was hit";
    }
  }
  // From a corner direction all three near faces show.
  const PinholeCamera corner = PinholeCamera::LookAt({0.4, 0.3, 0.5}, Vector3d::Zero(), Vector3d::UnitZ(), {});
  std::set<int> faces;
  for (const RayHit& h : RaycastMesh(cube, corner))
    if (h.triangle >= 0) faces.insert(FaceOf(cube, h.triangle));
  EXPECT_EQ(faces.size(), 3u);
}

TEST(Raycast, RangeIsExact) {
  const TriangleMesh cube = Box(Vector3d(-0.05, -0.05, -0.05), Vector3d(0.05, 0.05, 0.05));
  PinholeCamera intr;
  intr.width = 41;
  intr.height = 41;
  intr.cx = intr.cy = 20.5;  // the centre pixel's ray is the optical axis
  const PinholeCamera cam = PinholeCamera::LookAt({0, 0, 0.5}, Vector3d::Zero(), Vector3d::UnitY(), intr);
  const auto hits = RaycastMesh(cube, cam);
  EXPECT_NEAR(hits[20 * 41 + 20].range_m, 0.45, 1e-12);
}

TEST(Scene, SuperquadricStandsOnTheTableAndOnlyItsVisibleSideIsSeen) {
  ShapeSpec shape;
  shape.name = "bottle";
  Superquadric sq;
  sq.size = Vector3d(0.035, 0.035, 0.1);
  sq.epsilon = Eigen::Vector2d(0.1, 1.0);
  shape.superquadric = sq;
  SceneOptions o;
  o.noise_sigma_m = 0.0;
  o.seed = 4;
  auto scene = MakeScene(shape, o);
  ASSERT_TRUE(scene.ok()) << scene.status().message();
  const Superquadric& truth = scene->truth.superquadric();
  EXPECT_NEAR(truth.center.z() - truth.size.z(), -0.19, 1e-4);  // touching the table
  EXPECT_NEAR(truth.rotation.col(2).z(), 1.0, 1e-12);          // upright
  EXPECT_NEAR(truth.center.x(), -0.30, 0.031);
  ASSERT_GT(scene->object_points, 500u);
  EXPECT_EQ(scene->cloud.size(), scene->object_points);
  const Vector3d eye = scene->camera.position();
  std::size_t facing_away = 0;
  for (const auto& p : scene->cloud.points) {
    EXPECT_NEAR(InsideOutside(truth, p), 1.0, 1e-6);
    EXPECT_GE(p.z(), -0.19 - 1e-9);
    const Vector3d n = truth.rotation * SurfaceNormal(truth.size, truth.epsilon, truth.ObjectFromWorld(p));
    const double cosine = n.dot((eye - p).normalized());
    EXPECT_GT(cosine, -0.1);            // at worst grazing, at the silhouette
    facing_away += cosine < 0.0 ? 1 : 0;  // the rim of the nearly sharp cylinder
  }
  EXPECT_LT(facing_away, scene->cloud.size() / 100);
  // Deterministic in the seed, different across seeds.
  auto again = MakeScene(shape, o);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->cloud.points, scene->cloud.points);
  o.seed = 5;
  auto other = MakeScene(shape, o);
  ASSERT_TRUE(other.ok());
  EXPECT_NE(other->truth.superquadric().center, truth.center);
}

TEST(Scene, NonConvexMeshesHideParts) {
  // A tall box in front (towards the camera, which stands behind the robot at x ~ 0) of a short one:
  // from the iCub's eyes the short box is in the tall one's shadow, except for its top.
  TriangleMesh mesh = Box(Vector3d(0.02, -0.04, -0.08), Vector3d(0.04, 0.04, 0.08));   // tall, nearer the robot
  TriangleMesh behind = Box(Vector3d(-0.06, -0.02, -0.08), Vector3d(-0.03, 0.02, -0.06));  // short, farther
  mesh.Append(behind);
  ShapeSpec shape;
  shape.name = "two boxes";
  shape.mesh = mesh;
  shape.mesh_path = "two_boxes.obj";
  SceneOptions o;
  o.noise_sigma_m = 0.0;
  o.random_yaw = false;
  o.position_jitter_m = 0.0;
  o.camera_jitter_m = 0.0;
  o.camera_position = Vector3d(0.2, 0.0, -0.05);  // low, so that the tall box hides the short one
  auto scene = MakeScene(shape, o);
  ASSERT_TRUE(scene.ok()) << scene.status().message();
  const Vector3d offset = scene->truth.box_center() - Vector3d(-0.01, 0.0, 0.0);
  int on_short = 0;
  for (const auto& p : scene->cloud.points) {
    const Vector3d q = p - offset;
    if (q.x() < -0.029) ++on_short;
  }
  EXPECT_EQ(on_short, 0) << "points of the hidden box were seen through the front one";
  EXPECT_GT(scene->cloud.size(), 200u);
}

TEST(Scene, TablePointsOutliersAndBadOptions) {
  ShapeSpec shape;
  shape.superquadric = Superquadric{Vector3d(0.04, 0.04, 0.04), Eigen::Vector2d(1, 1)};
  SceneOptions o;
  o.table_radius_m = 0.15;
  o.outlier_fraction = 0.1;
  o.max_points = 300;
  auto scene = MakeScene(shape, o);
  ASSERT_TRUE(scene.ok());
  EXPECT_EQ(scene->object_points, 300u);
  EXPECT_EQ(scene->outliers, 30u);
  EXPECT_GT(scene->table_points, 1000u);
  EXPECT_EQ(scene->cloud.size(), 330u + scene->table_points);
  for (std::size_t i = 300; i < 300 + scene->table_points; ++i)
    EXPECT_NEAR(scene->cloud.points[i].z(), -0.19, 0.006);  // 1 mm noise, 5 sigma
  o.noise_sigma_m = -1.0;
  EXPECT_EQ(MakeScene(shape, o).status().code(), StatusCode::kInvalidArgument);
  o.noise_sigma_m = 0.0;
  o.camera_position = Vector3d(-0.3, 0.0, -0.5);  // under the table, looking up: the table hides everything
  EXPECT_EQ(MakeScene(shape, o).status().code(), StatusCode::kInvalidInput);
}

}  // namespace
}  // namespace sq::eval_scene_test
