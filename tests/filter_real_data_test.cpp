// sq-filter on the real clouds of ../shared/data (skipped when it is absent): the PCL mug scene
// (table plane against PCL's tutorial, the mug isolated and, through sq-fit, its radius), with
// the tutorial's crop and with default flags (the wall behind the table is not the table), the
// PCL milk/bottles Kinect frame (three objects as three clusters), the iCub cleanser cloud (stray
// points removed, the object kept) and the object-only clouds with default flags (no table found,
// the object kept whole).
#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include "filter_test_scene.h"
#include "sq/io/cloud_io.h"
#include "sq/io/json_io.h"
#include "test_support.h"

namespace sq::filter_real_data_test {
namespace {

std::string Shared(const std::string& rel) { return test::SharedDataDir() + "/" + rel; }

// The PCL cylinder tutorial keeps z < 1.5 m before segmenting.
const char* kMugCrop = " --crop -10,-10,0,10,10,1.5";

TEST(FilterRealDataTest, MugSceneTableMatchesPclTutorialAndMugIsIsolated) {
  SQ_REQUIRE_SHARED_DATA();
  const std::string dir = test::ScratchDir();
  const std::string table = dir + "/table.json", mug = dir + "/mug.pcd", report = dir + "/report.json";
  auto r = test::Run(test::ToolPath("sq-filter") + " " + Shared("pcl/table_scene_mug_stereo_textured.pcd") + kMugCrop +
                     " --table " + table + " --report " + report + " -o " + mug);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto rep = ReadJsonFile(report);
  ASSERT_TRUE(rep.ok());
  EXPECT_EQ((*rep)["steps"][1]["points_out"].get<std::size_t>(), 139897u);  // z < 1.5 m, as in shared/data/README.md

  auto plane_json = ReadJsonFile(table);
  ASSERT_TRUE(plane_json.ok());
  auto plane = PlaneFromJson(*plane_json, table);
  ASSERT_TRUE(plane.ok());
  // PCL's tutorial: n = (-0.0162, 0.8377, 0.5459), d = -0.5288, whose normal points away from the
  // camera; ours points to the objects' side (the camera's), so it is the flipped plane.
  const Plane pcl_plane = Plane{Eigen::Vector3d(-0.0162, 0.8377, 0.5459).normalized(), -0.5288}.Flipped();
  EXPECT_LT(test::AngleDeg(plane->normal, pcl_plane.normal), 2.0);
  EXPECT_NEAR(plane->offset, pcl_plane.offset, 0.01);
  EXPECT_GT(plane->SignedDistance(Eigen::Vector3d::Zero()), 0.0);

  // The mug: on the table, mug-sized (body diameter 7.9 cm, with handle ~12 cm, height ~10 cm).
  auto cloud = ReadCloud(mug);
  ASSERT_TRUE(cloud.ok());
  EXPECT_GT(cloud->cloud.size(), 300u);
  double h_max = 0.0;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (const auto& p : cloud->cloud.points) {
    const double h = plane->SignedDistance(p);
    EXPECT_GT(h, 0.0);
    h_max = std::max(h_max, h);
    lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  }
  EXPECT_GT(h_max, 0.07);
  EXPECT_LT(h_max, 0.14);
  EXPECT_LT((hi - lo).maxCoeff(), 0.16);
}

// Default flags on the whole scene: the wall behind the table holds more points than the table
// and is the first RANSAC plane; the support rule takes the table, and the mug keeps its bottom.
TEST(FilterRealDataTest, MugSceneDefaultFlagsTakeTheTableNotTheWall) {
  SQ_REQUIRE_SHARED_DATA();
  const std::string dir = test::ScratchDir();
  const std::string table = dir + "/table.json", mug = dir + "/mug.pcd", report = dir + "/report.json";
  auto r = test::Run(test::ToolPath("sq-filter") + " " + Shared("pcl/table_scene_mug_stereo_textured.pcd") +
                     " --table " + table + " --report " + report + " -o " + mug);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto plane = PlaneFromJson(*ReadJsonFile(table), table);
  ASSERT_TRUE(plane.ok());
  const Plane pcl_plane = Plane{Eigen::Vector3d(-0.0162, 0.8377, 0.5459).normalized(), -0.5288}.Flipped();
  EXPECT_LT(test::AngleDeg(plane->normal, pcl_plane.normal), 2.0);
  EXPECT_NEAR(plane->offset, pcl_plane.offset, 0.01);
  auto rep = ReadJsonFile(report);
  ASSERT_TRUE(rep.ok());
  ASSERT_GE((*rep)["plane_candidates"].size(), 2u);
  EXPECT_FALSE((*rep)["plane_candidates"][0]["chosen"].get<bool>()) << (*rep)["plane_candidates"].dump();

  auto cloud = ReadCloud(mug);
  ASSERT_TRUE(cloud.ok());
  EXPECT_GT(cloud->cloud.size(), 700u);
  double h_min = 1.0, h_max = 0.0;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (const auto& p : cloud->cloud.points) {
    const double h = plane->SignedDistance(p);
    h_min = std::min(h_min, h), h_max = std::max(h_max, h);
    lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  }
  EXPECT_GT(h_max, 0.07);
  EXPECT_LT(h_max, 0.14);
  EXPECT_LT((hi - lo).maxCoeff(), 0.16);
  EXPECT_LT(h_min, 0.006) << "the mug lost its bottom";
  EXPECT_GT(h_min, 0.0);
}

class MugFitTest : public ::testing::TestWithParam<const char*> {};

TEST_P(MugFitTest, ThroughSqFitRecoversTheBodyRadius) {
  SQ_REQUIRE_SHARED_DATA();
  const std::string fit = test::ToolPath("sq-fit");
  if (!test::FileExists(fit)) GTEST_SKIP() << "sq-fit is not built yet: skipping the filter | fit test";
  const std::string dir = test::ScratchDir(), table = dir + "/table.json";
  auto r = test::Run(test::ToolPath("sq-filter") + " " + Shared("pcl/table_scene_mug_stereo_textured.pcd") + GetParam() +
                     " --table " + table + " | " + fit);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = ParseJson(r.out, "sq-fit output");
  ASSERT_TRUE(j.ok()) << j.status().message();
  auto model = SuperquadricFromJson((*j)["superquadric"], "superquadric");
  ASSERT_TRUE(model.ok()) << model.status().message();
  auto plane = PlaneFromJson(*ReadJsonFile(table), table);
  ASSERT_TRUE(plane.ok());
  // The axis nearest the table normal is the mug's height; the smaller of the other two semi-axes
  // is the body radius (the handle lengthens the other).
  int height_axis = 0;
  Eigen::Vector3d alignment;
  for (int a = 0; a < 3; ++a) alignment[a] = std::abs(model->rotation.col(a).dot(plane->normal));
  alignment.maxCoeff(&height_axis);
  double radius = 1e9;
  for (int a = 0; a < 3; ++a)
    if (a != height_axis) radius = std::min(radius, model->size[a]);
  EXPECT_NEAR(radius, 0.0396, 0.005) << r.out;
}

INSTANTIATE_TEST_SUITE_P(CropAndDefault, MugFitTest, ::testing::Values(kMugCrop, ""));

// Pixel boxes of the three objects in the 640 x 480 Kinect image (read off the RGB picture):
// the milk carton in the middle, the bleach bottle on the right, the detergent bottle on the left.
struct PixelBox {
  const char* name;
  int u0, v0, u1, v1;
};
constexpr PixelBox kMilkObjects[] = {{"carton", 235, 75, 325, 220}, {"bleach", 405, 90, 495, 250},
                                     {"detergent", 90, 150, 190, 290}};

TEST(FilterRealDataTest, MilkSceneObjectsAreDistinctClusters) {
  SQ_REQUIRE_SHARED_DATA();
  const std::string dir = test::ScratchDir();
  auto r = test::Run(test::ToolPath("sq-filter") + " " + Shared("pcl/milk_cartoon_all_small_clorox.pcd") +
                     " --all -o " + dir + "/cluster.pcd");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<PointCloud> clusters;
  for (int k = 0;; ++k) {
    const std::string path = dir + "/cluster_" + std::to_string(k) + ".pcd";
    if (!test::FileExists(path)) break;
    auto c = ReadCloud(path);
    ASSERT_TRUE(c.ok());
    clusters.push_back(c->cloud);
  }
  ASSERT_GE(clusters.size(), 3u);
  // Which cluster owns most of the points seen in each object's box (pinhole f = 525)?
  std::vector<int> owners;
  for (const auto& box : kMilkObjects) {
    int owner = -1;
    std::size_t best = 0;
    for (std::size_t k = 0; k < clusters.size(); ++k) {
      std::size_t inside = 0;
      for (const auto& p : clusters[k].points) {
        const double u = 525.0 * p.x() / p.z() + 319.5, v = 525.0 * p.y() / p.z() + 239.5;
        inside += u >= box.u0 && u <= box.u1 && v >= box.v0 && v <= box.v1;
      }
      if (inside > best) best = inside, owner = static_cast<int>(k);
    }
    ASSERT_GE(owner, 0) << box.name;
    EXPECT_GT(best, 500u) << box.name;
    // The owner is this object alone: most of its points are inside this object's box.
    EXPECT_GT(best, 0.7 * clusters[owner].size()) << box.name << " shares its cluster";
    owners.push_back(owner);
  }
  std::sort(owners.begin(), owners.end());
  EXPECT_EQ(std::unique(owners.begin(), owners.end()), owners.end()) << "two objects in one cluster";
}

TEST(FilterRealDataTest, CleanserStrayPointsRemovedObjectKept) {
  SQ_REQUIRE_SHARED_DATA();
  auto read = ReadCloud(Shared("find-superquadric/cleanser.txt"));
  ASSERT_TRUE(read.ok());
  PointCloud cloud = read->cloud;
  const std::size_t object_points = cloud.size();
  ASSERT_EQ(object_points, 5864u);
  ASSERT_EQ(test::CountTag(cloud, test::kOutlierTag), 0u);
  // 300 stray points, uniform in the object's box grown by 10 cm but at least 3 cm from it (stereo
  // mismatches), tagged pure blue.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (const auto& p : cloud.points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  lo.array() -= 0.1, hi.array() += 0.1;
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::size_t strays = 0;
  while (strays < 300) {
    const Eigen::Vector3d p = lo + Eigen::Vector3d(unit(rng), unit(rng), unit(rng)).cwiseProduct(hi - lo);
    bool near = false;
    for (std::size_t i = 0; i < object_points && !near; ++i) near = (cloud.points[i] - p).norm() < 0.03;
    if (near) continue;
    cloud.points.push_back(p);
    cloud.rgb.push_back(test::kOutlierTag);
    ++strays;
  }
  cloud.width = static_cast<std::uint32_t>(cloud.size());
  const std::string dir = test::ScratchDir();
  ASSERT_TRUE(WriteCloud(cloud, dir + "/noisy.txt").ok());

  // No table in these clouds (--plane off); no downsampling, so that counts are the file's points.
  for (const std::string input : {Shared("find-superquadric/cleanser.txt"), dir + "/noisy.txt"}) {
    auto r = test::Run(test::ToolPath("sq-filter") + " " + input + " --plane off --voxel 0 -o " + dir + "/out.txt");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto out = ReadCloud(dir + "/out.txt");
    ASSERT_TRUE(out.ok());
    const std::size_t stray_kept = test::CountTag(out->cloud, test::kOutlierTag);
    const std::size_t object_kept = out->cloud.size() - stray_kept;
    EXPECT_EQ(stray_kept, 0u) << input;
    EXPECT_GE(object_kept, 0.9 * object_points) << input;
    // The object's extent is intact (the filter trims edges, it does not eat the object).
    Eigen::Vector3d klo = Eigen::Vector3d::Constant(1e9), khi = -klo;
    for (const auto& p : out->cloud.points) klo = klo.cwiseMin(p), khi = khi.cwiseMax(p);
    EXPECT_LT(((khi - klo) - (hi - lo - Eigen::Vector3d::Constant(0.2))).cwiseAbs().maxCoeff(), 0.01) << input;
  }
}

// The object-only clouds (iCub root-frame views, the segmented PCL milk carton) with default
// flags: their largest planes are faces of the object, so no table is found (said on stderr) and
// the object is kept: at least 85% of the file's points within 1 cm of a kept point.
class ObjectOnlyTest : public ::testing::TestWithParam<const char*> {};

TEST_P(ObjectOnlyTest, DefaultFlagsKeepTheWholeObject) {
  SQ_REQUIRE_SHARED_DATA();
  const std::string input = Shared(GetParam()), dir = test::ScratchDir(), out = dir + "/out.txt";
  auto r = test::Run(test::ToolPath("sq-filter") + " " + input + " -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("no table found"), std::string::npos) << r.err;
  auto in = ReadCloud(input);
  auto kept = ReadCloud(out);
  ASSERT_TRUE(in.ok() && kept.ok());
  std::size_t covered = 0;
  for (const auto& p : in->cloud.points)
    for (const auto& q : kept->cloud.points)
      if ((p - q).squaredNorm() <= 1e-4) {
        ++covered;
        break;
      }
  EXPECT_GE(covered, 0.85 * in->cloud.size()) << covered << " of " << in->cloud.size();
  // --plane required refuses, naming the plane step.
  r = test::Run(test::ToolPath("sq-filter") + " " + input + " --plane required -o " + dir + "/refused.txt");
  EXPECT_EQ(r.exit_code, 4);
  EXPECT_NE(r.err.find("plane: no support plane"), std::string::npos) << r.err;
  EXPECT_FALSE(test::FileExists(dir + "/refused.txt"));
}

INSTANTIATE_TEST_SUITE_P(RealObjects, ObjectOnlyTest,
                         ::testing::Values("find-superquadric/box.txt", "find-superquadric/car.txt",
                                           "find-superquadric/cleanser.txt", "find-superquadric/cylinder.txt",
                                           "find-superquadric/toy.txt", "superquadric-lib/example-bottle",
                                           "superquadric-lib/example-drill", "pcl/milk.pcd"));

}  // namespace
}  // namespace sq::filter_real_data_test
