// Which plane sq-filter takes for the table (synthetic scenes, no ../shared needed): the table a
// larger wall rises behind, an object-only cloud whose largest plane is one of its faces, and the
// object's bottom centimetre given back from the plane band.
#include <random>

#include <gtest/gtest.h>

#include "filter_test_scene.h"
#include "sq/eval/scene.h"
#include "sq/filter/filter.h"

namespace sq::filter_support_test {
namespace {

using test::AngleDeg;
using test::CountTag;
using test::MakeTableScene;
using test::ObjectTag;
using test::SceneSpec;

constexpr std::uint32_t kWallTag = 0x00ffff;

// The default table scene (0.6 m square table, z up, a 6 x 6 x 10 cm object at its centre, camera
// at (0, -0.5, 0.6)) with a 1.2 m x 1 m wall rising from the table's far edge, sampled at 3 mm: the
// wall holds several times the table's points, as in the PCL mug scene.
test::Scene WallScene() {
  SceneSpec spec;
  spec.objects[0].num_points = 3000;  // sampled as densely as the wall (the outlier step compares densities)
  auto scene = MakeTableScene(spec);
  std::mt19937_64 rng(21);
  std::normal_distribution<double> gauss(0.0, spec.noise_sigma_m);
  for (double x = -0.6; x <= 0.6; x += 0.003)
    for (double z = 0.0; z <= 1.0; z += 0.003) {
      scene.cloud.points.push_back({x, 0.3 + gauss(rng), z});
      scene.cloud.rgb.push_back(kWallTag);
    }
  scene.cloud.width = static_cast<std::uint32_t>(scene.cloud.size());
  return scene;
}

TEST(FilterSupportTest, WallBehindTheTableIsNotTheTable) {
  const auto scene = WallScene();
  ASSERT_GT(CountTag(scene.cloud, kWallTag), 3 * CountTag(scene.cloud, test::kTableTag));
  FilterOptions o;
  o.viewpoint = SceneSpec{}.camera;
  auto r = FilterScene(scene.cloud, o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_TRUE(r->plane.has_value());
  std::string verdicts;
  for (const auto& c : r->plane_candidates)
    verdicts += std::to_string(c.inliers) + " inliers, size " + std::to_string(c.size_m) + ", " +
                std::to_string(c.object_points) + " on it, " + std::to_string(c.below) + " behind: " + c.verdict + "\n";
  EXPECT_LT(AngleDeg(r->plane->normal, scene.truth.normal), 1.0) << verdicts;
  EXPECT_NEAR(r->plane->offset, scene.truth.offset, 0.003);
  // The wall was the first candidate (RANSAC finds the largest plane first), and nothing stands
  // on it; the table, which holds the object, won.
  ASSERT_GE(r->plane_candidates.size(), 2u);
  EXPECT_LT(AngleDeg(r->plane_candidates[0].plane.normal, -Eigen::Vector3d::UnitY()), 1.0);
  EXPECT_FALSE(r->plane_candidates[0].chosen);
  EXPECT_EQ(r->plane_candidates[0].object_points, 0u);
  for (const auto& c : r->clusters)
    verdicts += "cluster " + std::to_string(c.size()) + " points, " + std::to_string(CountTag(c, kWallTag)) +
                " wall, " + std::to_string(CountTag(c, ObjectTag(0))) + " object\n";
  // The object is the object, not the wall: the wall's cluster is too large to stand on the table.
  EXPECT_EQ(CountTag(r->object, kWallTag), 0u) << verdicts;
  EXPECT_GT(CountTag(r->object, ObjectTag(0)), 0.9 * r->object.size());
  EXPECT_GT(r->object.size(), 100u);
  // Required: the same plane, no failure.
  o.plane_mode = PlaneMode::kRequired;
  auto required = FilterScene(scene.cloud, o);
  ASSERT_TRUE(required.ok()) << required.status().message();
  EXPECT_EQ(required->plane->Coefficients(), r->plane->Coefficients());
}

// A box seen face-on: its large front face is the largest plane of the cloud.
PointCloud BoxFaceOn() {
  Superquadric box;
  box.size = {0.09, 0.04, 0.07};  // a 18 x 8 x 14 cm box
  box.epsilon = {0.1, 0.1};
  box.center = {-0.35, 0.0, -0.05};
  PartialViewOptions view;
  view.camera_position = {-0.05, -0.3, 0.2};  // sees the +x, -y and top faces
  view.num_points = 3000;
  view.noise_sigma_m = 0.001;
  view.seed = 4;
  return MakePartialView(box, view).cloud;
}

TEST(FilterSupportTest, ObjectOnlyCloudWithABigFlatFaceKeepsTheObject) {
  const PointCloud cloud = BoxFaceOn();
  FilterOptions o;
  o.voxel_size_m = 0.0;
  auto r = FilterScene(cloud, o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_FALSE(r->plane.has_value());
  EXPECT_NE(r->plane_note.find("no support plane"), std::string::npos) << r->plane_note;
  EXPECT_NE(r->plane_note.find("face"), std::string::npos) << r->plane_note;
  // The whole box (a few noisy edge points may go in the outlier step).
  ASSERT_FALSE(r->plane_candidates.empty());
  EXPECT_GT(r->plane_candidates[0].inliers, 0.2 * cloud.size());
  EXPECT_GT(r->object.size(), 0.95 * cloud.size());
  // RANSAC did find the face (a candidate with most of the points), and the rule rejected it.
  // Required: a refusal that names the plane step.
  o.plane_mode = PlaneMode::kRequired;
  auto required = FilterScene(cloud, o);
  ASSERT_FALSE(required.ok());
  EXPECT_EQ(required.status().code(), StatusCode::kInfeasible);
  EXPECT_EQ(required.status().message().rfind("plane: no support plane", 0), 0u) << required.status().message();
}

TEST(FilterSupportTest, ObjectKeepsItsBottom) {
  SceneSpec spec;
  spec.outliers = 0;
  spec.objects[0].epsilon = {0.1, 1.0};  // a cylinder: straight sides down to the table
  spec.objects[0].num_points = 2000;
  const auto scene = MakeTableScene(spec);
  // The object's points inside the plane band but above the table's noise (2 mm .. 1 cm).
  std::size_t bottom_in = 0;
  for (std::size_t i = 0; i < scene.cloud.size(); ++i) {
    const double h = scene.truth.SignedDistance(scene.cloud.points[i]);
    bottom_in += scene.cloud.rgb[i] == ObjectTag(0) && h > 0.003 && h <= 0.01;
  }
  ASSERT_GT(bottom_in, 50u);
  auto count_bottom = [&](const PointCloud& object, double* lowest) {
    std::size_t n = 0;
    *lowest = 1.0;
    for (std::size_t i = 0; i < object.size(); ++i) {
      if (object.rgb[i] != ObjectTag(0)) continue;
      const double h = scene.truth.SignedDistance(object.points[i]);
      n += h > 0.003 && h <= 0.01;
      *lowest = std::min(*lowest, h);
    }
    return n;
  };
  FilterOptions o;
  o.voxel_size_m = 0.0;
  o.viewpoint = spec.camera;
  auto r = FilterScene(scene.cloud, o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  double lowest = 0.0;
  EXPECT_GT(count_bottom(r->object, &lowest), 0.8 * bottom_in);
  EXPECT_LT(lowest, 0.004);  // the object reaches down to the table
  EXPECT_GT(r->bottom_points, 0.8 * bottom_in);
  // Few table points join: those above its noise under the object's footprint.
  EXPECT_LT(CountTag(r->object, test::kTableTag), 0.02 * r->object.size());
  // With the bottom cut, the object starts at the band's top.
  o.plane_keep_bottom = false;
  auto cut = FilterScene(scene.cloud, o);
  ASSERT_TRUE(cut.ok());
  EXPECT_EQ(count_bottom(cut->object, &lowest), 0u);
  EXPECT_GT(lowest, 0.0095);
  EXPECT_EQ(cut->bottom_points, 0u);
}

// A cereal box (about 20 x 7 x 26 cm) on a table disc of 10 cm radius, of which the box hides most:
// the box's large face is the largest plane and its other faces are candidates too. Never a face
// for the table: either the table (within 2 degrees) or the refusal that keeps every point.
TEST(FilterSupportTest, BigBoxOnASmallTableNeverTakesAFace) {
  auto box = PaperObject("cereal_box");
  ASSERT_TRUE(box.ok());
  int refused = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SceneOptions so;
    so.table_radius_m = 0.1;
    so.seed = seed;
    auto scene = MakeScene(*box, so);
    ASSERT_TRUE(scene.ok()) << scene.status().message();
    auto r = FilterScene(scene->cloud, FilterOptions{});
    ASSERT_TRUE(r.ok()) << "seed " << seed << ": " << r.status().message();
    if (r->plane) {
      EXPECT_LT(AngleDeg(r->plane->normal, scene->table.normal), 2.0) << "seed " << seed;
      EXPECT_NEAR(r->plane->SignedDistance(Vector3d(-0.3, 0.0, -0.19)), 0.0, 0.005) << "seed " << seed;
    } else {
      ++refused;
      EXPECT_NE(r->plane_note.find("no support plane"), std::string::npos) << r->plane_note;
      // Every point that reached the plane step is kept but for what the density and outlier
      // steps drop and, with the table left in, a second cluster.
      std::size_t reached = 0;
      for (const auto& step : r->steps)
        if (step.name == "plane") reached = step.points_in;
      EXPECT_GT(r->object.size(), 0.6 * reached) << "seed " << seed;
    }
  }
  RecordProperty("refused", refused);
}

}  // namespace
}  // namespace sq::filter_support_test
