// The whole sq-filter chain on synthetic table-top scenes with known truth (no ../shared needed):
// tilted tables and the side of the normal, the object cluster, choice among several objects,
// fields kept, and the failures of bad input.
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "filter_test_scene.h"
#include "sq/filter/filter.h"

namespace sq::filter_scene_test {
namespace {

using test::AngleDeg;
using test::CountTag;
using test::MakeTableScene;
using test::ObjectTag;
using test::SceneSpec;

// Camera 0.7 m from the table centre, on the objects' side, looking down at `elevation_deg`.
Eigen::Vector3d CameraAbove(const Eigen::Vector3d& up, const Eigen::Vector3d& table_center, double elevation_deg) {
  const Eigen::Vector3d n = up.normalized(), side = n.unitOrthogonal();
  const double e = elevation_deg * M_PI / 180.0;
  return table_center + 0.7 * (std::sin(e) * n + std::cos(e) * side);
}

struct TiltCase {
  Eigen::Vector3d up;
  double elevation_deg;
};

class TiltedTableTest : public ::testing::TestWithParam<TiltCase> {};

TEST_P(TiltedTableTest, PlaneOrientedAndObjectIsolated) {
  SceneSpec spec;
  spec.up = GetParam().up;
  spec.table_center = Eigen::Vector3d(0.1, -0.2, 0.8);
  spec.camera = CameraAbove(spec.up, spec.table_center, GetParam().elevation_deg);
  const auto scene = MakeTableScene(spec);
  const std::size_t object_in = CountTag(scene.cloud, ObjectTag(0));

  for (TableSide side : {TableSide::kViewpoint, TableSide::kClusters}) {
    FilterOptions o;
    o.voxel_size_m = 0.0;  // count exact points
    o.table_side = side;
    o.viewpoint = spec.camera;
    auto r = FilterScene(scene.cloud, o);
    ASSERT_TRUE(r.ok()) << r.status().message();
    ASSERT_TRUE(r->plane.has_value());
    EXPECT_LT(AngleDeg(r->plane->normal, scene.truth.normal), 0.5) << TableSideName(side);
    EXPECT_NEAR(r->plane->offset, scene.truth.offset, 0.002);
    // The object with its bottom centimetre (inside the plane band, given back), minus a few edge
    // points.
    const std::size_t object_out = CountTag(r->object, ObjectTag(0));
    EXPECT_GT(object_out, 0.95 * object_in);
    // A few table points above the noise under the object's footprint, and a couple of uniform
    // outliers within the clustering distance of the object, may join it.
    EXPECT_LE(r->object.size() - object_out, 0.02 * object_out) << "the cluster holds table or outlier points";
  }
}

INSTANTIATE_TEST_SUITE_P(Tilts, TiltedTableTest,
                         ::testing::Values(TiltCase{{0, 0, 1}, 60}, TiltCase{{0.3, 0, 1}, 40},
                                           TiltCase{{0, -0.84, -0.55}, 45},  // the mug scene's table
                                           TiltCase{{-1, 0.5, 0.2}, 30}, TiltCase{{0, 0, -1}, 70}));

TEST(FilterSceneTest, ViewpointAtTheOriginOrientsACameraFrameCloud) {
  // Camera at the origin (the default viewpoint), table below it in the optical frame (y down).
  SceneSpec spec;
  spec.up = Eigen::Vector3d(0.0, -0.84, -0.55);
  spec.table_center = Eigen::Vector3d(0.0, 0.3, 0.9);
  spec.camera = Eigen::Vector3d::Zero();
  const auto scene = MakeTableScene(spec);
  auto r = FilterScene(scene.cloud, FilterOptions{});
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_LT(AngleDeg(r->plane->normal, scene.truth.normal), 0.5);
  EXPECT_GT(r->plane->SignedDistance(Eigen::Vector3d::Zero()), 0.0);
  // Default chain (downsampled): the object's cluster is the object (and at most 1% of table
  // points above the table's noise under its footprint, which come with its bottom).
  EXPECT_GE(CountTag(r->object, ObjectTag(0)), 0.99 * r->object.size());
  EXPECT_GT(r->object.size(), 100u);
}

TEST(FilterSceneTest, ClustersDecideTheSideWhenTheViewpointIsWrong) {
  SceneSpec spec;
  spec.up = Eigen::Vector3d(0.0, 0.5, 1.0);
  spec.camera = CameraAbove(spec.up, spec.table_center, 45);
  const auto scene = MakeTableScene(spec);
  FilterOptions o;
  // The camera mirrored through the table: a viewpoint on the wrong side.
  o.viewpoint = spec.camera - 2.0 * scene.truth.SignedDistance(spec.camera) * scene.truth.normal;
  // The viewpoint rule is fooled: the table, turned upside down, has the object behind it, so it
  // is taken for an object's face and no support plane is found.
  std::vector<PlaneCandidateReport> candidates;
  auto wrong = DetectSupportPlane(scene.cloud, o, &candidates);
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.status().message().find("behind it"), std::string::npos) << wrong.status().message();
  ASSERT_FALSE(candidates.empty());
  EXPECT_GT(AngleDeg(candidates[0].plane.normal, scene.truth.normal), 179.0);
  o.table_side = TableSide::kClusters;
  auto r = FilterScene(scene.cloud, o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_LT(AngleDeg(r->plane->normal, scene.truth.normal), 0.5);
  EXPECT_LE(r->object.size() - CountTag(r->object, ObjectTag(0)), 2u);  // a stray outlier may touch it
}

TEST(FilterSceneTest, UpDirectionConstrainsAndOrientsThePlane) {
  SceneSpec spec;
  spec.up = Eigen::Vector3d(0.2, 0.0, 1.0);
  spec.camera = CameraAbove(spec.up, spec.table_center, 50);
  const auto scene = MakeTableScene(spec);
  FilterOptions o;
  o.viewpoint = -spec.camera;  // a wrong viewpoint: `up` must win
  o.up = Eigen::Vector3d::UnitZ();
  auto r = FilterScene(scene.cloud, o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_LT(AngleDeg(r->plane->normal, scene.truth.normal), 0.5);
  // An up direction 60 degrees off the table: no plane qualifies.
  o.up = Eigen::Vector3d(1.0, 0.0, 0.4);
  o.plane_mode = PlaneMode::kRequired;
  auto none = FilterScene(scene.cloud, o);
  EXPECT_EQ(none.status().code(), StatusCode::kInfeasible);
  EXPECT_NE(none.status().message().find("plane"), std::string::npos);
}

TEST(FilterSceneTest, SeveralObjectsAreSeparateClustersAndCanBeChosen) {
  SceneSpec spec;
  spec.objects = {test::SceneObject{{-0.12, 0.0}, {0.03, 0.03, 0.06}, {0.3, 0.3}, 900},
                  test::SceneObject{{0.0, 0.1}, {0.025, 0.04, 0.03}, {1.0, 1.0}, 600},
                  test::SceneObject{{0.12, -0.05}, {0.02, 0.02, 0.08}, {0.5, 1.0}, 400}};
  spec.camera = CameraAbove(spec.up, spec.table_center, 55);
  const auto scene = MakeTableScene(spec);
  FilterOptions o;
  o.viewpoint = spec.camera;
  auto r = FilterScene(scene.cloud, o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ(r->clusters.size(), 3u);
  // Each cluster is one object, all of it from one tag.
  std::set<std::uint32_t> tags;
  for (const auto& c : r->clusters) {
    ASSERT_FALSE(c.empty());
    const std::uint32_t tag = c.rgb.front();
    EXPECT_EQ(CountTag(c, tag), c.size());
    tags.insert(tag);
  }
  EXPECT_EQ(tags.size(), 3u);
  // Nearest to object 2's centre, and inside a box around object 1.
  o.choice = ClusterChoice::kNearest;
  o.near_point = scene.objects[2].center;
  auto near = FilterScene(scene.cloud, o);
  ASSERT_TRUE(near.ok());
  EXPECT_EQ(near->object.rgb.front(), ObjectTag(2));
  o.choice = ClusterChoice::kInBox;
  o.choice_box_min = scene.objects[1].center - Eigen::Vector3d::Constant(0.03);
  o.choice_box_max = scene.objects[1].center + Eigen::Vector3d::Constant(0.03);
  auto boxed = FilterScene(scene.cloud, o);
  ASSERT_TRUE(boxed.ok());
  EXPECT_EQ(boxed->object.rgb.front(), ObjectTag(1));
}

TEST(FilterSceneTest, OutliersRemovedAndFieldsKept) {
  SceneSpec spec;
  spec.outliers = 400;
  const auto scene0 = MakeTableScene(spec);
  PointCloud cloud = scene0.cloud;
  // An extra field equal to the point's x, to check it travels with its point.
  cloud.extra_names = {"x_copy"};
  for (const auto& p : cloud.points) cloud.extra.push_back(static_cast<float>(p.x()));
  FilterOptions o;
  o.voxel_size_m = 0.0;
  o.viewpoint = spec.camera;
  auto r = FilterScene(cloud, o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(CountTag(r->object, test::kOutlierTag), 0u);
  ASSERT_EQ(r->object.extra_names, cloud.extra_names);
  ASSERT_EQ(r->object.extra.size(), r->object.size());
  for (std::size_t i = 0; i < r->object.size(); ++i)
    EXPECT_FLOAT_EQ(r->object.extra[i], static_cast<float>(r->object.points[i].x()));
  // Without clustering, what is left after the plane, density and outlier steps: at most 2% of
  // the outliers survive (those that happen to fall on the object or next to it).
  o.cluster = false;
  auto unclustered = FilterScene(cloud, o);
  ASSERT_TRUE(unclustered.ok());
  EXPECT_LE(CountTag(unclustered->object, test::kOutlierTag), 8u);
  EXPECT_EQ(unclustered->steps[4].name, "density");
  EXPECT_GT(unclustered->steps[4].removed(), 0u);
}

TEST(FilterSceneTest, DeterministicAndNonFiniteDropped) {
  SceneSpec spec;
  auto scene = MakeTableScene(spec);
  scene.cloud.points.insert(scene.cloud.points.begin(), Eigen::Vector3d::Constant(NAN));
  scene.cloud.rgb.insert(scene.cloud.rgb.begin(), 0);
  FilterOptions o;
  o.viewpoint = spec.camera;
  auto a = FilterScene(scene.cloud, o), b = FilterScene(scene.cloud, o);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->steps[0].removed(), 1u);
  EXPECT_EQ(a->object.points, b->object.points);
  EXPECT_EQ(a->plane->Coefficients(), b->plane->Coefficients());
}

TEST(FilterSceneTest, BadInputFailsWithTheStepNamed) {
  SceneSpec spec;
  const auto scene = MakeTableScene(spec);
  EXPECT_EQ(FilterScene(PointCloud{}, FilterOptions{}).status().code(), StatusCode::kInvalidInput);
  FilterOptions o;
  o.crop_min = Eigen::Vector3d::Constant(5.0);
  o.crop_max = Eigen::Vector3d::Constant(6.0);
  auto cropped = FilterScene(scene.cloud, o);
  EXPECT_EQ(cropped.status().code(), StatusCode::kInvalidInput);
  EXPECT_NE(cropped.status().message().find("crop"), std::string::npos);
  // A volume of uniform points holds no plane: required fails (kInfeasible), optional goes on.
  PointCloud volume;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 0.3);
  for (int i = 0; i < 2000; ++i) volume.points.push_back({unit(rng), unit(rng), unit(rng)});
  o = FilterOptions{};
  o.density_min_neighbours = 0;
  o.outlier_mean_k = 0;
  o.cluster = false;
  o.plane_min_inlier_fraction = 0.2;  // a 2 cm band through a 30 cm cube holds ~7-10%
  o.plane_mode = PlaneMode::kRequired;
  auto required = FilterScene(volume, o);
  EXPECT_EQ(required.status().code(), StatusCode::kInfeasible);
  EXPECT_NE(required.status().message().find("no plane"), std::string::npos) << required.status().message();
  o.plane_mode = PlaneMode::kOptional;
  auto optional = FilterScene(volume, o);
  ASSERT_TRUE(optional.ok()) << optional.status().message();
  EXPECT_FALSE(optional->plane.has_value());
  EXPECT_EQ(optional->object.size(), optional->steps[2].points_out);
  // Nothing on the table: the plane step leaves nothing.
  PointCloud table_only;
  for (std::size_t i = 0; i < scene.cloud.size(); ++i)
    if (scene.cloud.rgb[i] == test::kTableTag) table_only.points.push_back(scene.cloud.points[i]);
  auto empty_table = FilterScene(table_only, FilterOptions{});
  EXPECT_EQ(empty_table.status().code(), StatusCode::kInvalidInput);
  EXPECT_NE(empty_table.status().message().find("plane"), std::string::npos);
}

}  // namespace
}  // namespace sq::filter_scene_test
