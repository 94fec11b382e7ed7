// The sq-filter steps one by one, on hand-made clouds whose answer is known exactly.
#include <cmath>
#include <set>
#include <tuple>

#include <gtest/gtest.h>

#include "sq/filter/filter.h"

namespace sq::filter_steps_test {
namespace {

PointCloud FromPoints(const std::vector<Eigen::Vector3d>& points) {
  PointCloud c;
  c.points = points;
  c.width = static_cast<std::uint32_t>(points.size());
  return c;
}

// A square grid patch in the z = z0 plane: n x n points at `step` from `origin`.
std::vector<Eigen::Vector3d> Patch(const Eigen::Vector3d& origin, int n, double step) {
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) out.push_back(origin + Eigen::Vector3d(i * step, j * step, 0.0));
  return out;
}

TEST(FilterOptionsTest, DefaultsValidate) { EXPECT_TRUE(ValidateFilterOptions(FilterOptions{}).ok()); }

TEST(FilterOptionsTest, OutOfRangeFieldsAreNamed) {
  FilterOptions o;
  o.voxel_size_m = -1.0;
  auto s = ValidateFilterOptions(o);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("voxel_size_m"), std::string::npos) << s.message();
  o = FilterOptions{};
  o.crop_min = Eigen::Vector3d(1, 0, 0);
  o.crop_max = Eigen::Vector3d(0, 1, 1);
  EXPECT_FALSE(ValidateFilterOptions(o).ok());
  o = FilterOptions{};
  o.cluster_max_points = 10;
  o.cluster_min_points = 20;
  EXPECT_FALSE(ValidateFilterOptions(o).ok());
  o = FilterOptions{};
  o.cluster = false;
  o.choice = ClusterChoice::kNearest;
  EXPECT_FALSE(ValidateFilterOptions(o).ok());
}

TEST(FilterStepsTest, FiniteAndCrop) {
  PointCloud c = FromPoints({{0, 0, 0}, {NAN, 0, 0}, {0.5, 0.5, 0.5}, {2, 0, 0}, {0, 0, INFINITY}, {1, 1, 1}});
  EXPECT_EQ(FiniteIndices(c), (std::vector<std::size_t>{0, 2, 3, 5}));
  EXPECT_EQ(CropBoxIndices(c, Eigen::Vector3d::Constant(-0.1), Eigen::Vector3d::Constant(1.0)),
            (std::vector<std::size_t>{0, 2, 5}));
}

TEST(FilterStepsTest, DownsampleKeepsOneMeasuredPointPerVoxel) {
  // A 10 x 10 x 10 grid at 1 mm inside [0.5, 9.5] mm: 5 mm voxels split it 2 x 2 x 2.
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j)
      for (int k = 0; k < 10; ++k) pts.push_back(Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5) * 1e-3);
  const PointCloud c = FromPoints(pts);
  auto kept = DownsampleIndices(c, 0.005);
  ASSERT_TRUE(kept.ok()) << kept.status().message();
  ASSERT_EQ(kept->size(), 8u);
  std::set<std::tuple<int, int, int>> voxels;
  for (std::size_t i : *kept) {
    const Eigen::Vector3d p = c.points[i] / 0.005;
    voxels.insert({int(std::floor(p.x())), int(std::floor(p.y())), int(std::floor(p.z()))});
    // The kept point is the one nearest the voxel centre (2.5 mm from the voxel corner): 2.5 or 7.5 mm.
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(std::fmod(c.points[i][a] * 1e3, 5.0), 2.5, 1e-9);
  }
  EXPECT_EQ(voxels.size(), 8u);
}

TEST(FilterStepsTest, DownsampleHandlesExtentsBeyondIntVoxelNumbers) {
  // A 20 m x 10 m x 10 m cloud at 3 mm is ~7e10 voxels: more than UniformSampling's int numbering
  // holds. Every point is in its own voxel except the deliberate duplicates.
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 2000; ++i) {
    // Offsets keep every point at least 0.1 mm from a voxel face (float and double agree there).
    const Eigen::Vector3d p(i * 0.01 + 0.0011, std::fmod(i * 0.37, 10.0) + 0.0012, std::fmod(i * 0.53, 10.0) + 0.0013);
    pts.push_back(p);
    if (i % 10 == 0) pts.push_back(p + Eigen::Vector3d::Constant(1e-5));  // same voxel 
  }
  const PointCloud c = FromPoints(pts);
  std::set<std::tuple<long, long, long>> truth;
  for (const auto& p : pts)
    truth.insert({long(std::floor(p.x() / 0.003)), long(std::floor(p.y() / 0.003)), long(std::floor(p.z() / 0.003))});
  auto kept = DownsampleIndices(c, 0.003);
  ASSERT_TRUE(kept.ok()) << kept.status().message();
  EXPECT_EQ(kept->size(), truth.size());
}

TEST(FilterStepsTest, DensityFilterCountsNeighboursExcludingThePoint) {
  // A 5 x 5 patch at 1 mm, plus two far clusters: one point with exactly 3 neighbours within 2 mm
  // (kept at k = 3), one with 2 (removed at k = 3).
  std::vector<Eigen::Vector3d> pts = Patch(Eigen::Vector3d::Zero(), 5, 0.001);
  const Eigen::Vector3d a(1, 0, 0), b(2, 0, 0);
  for (int i = 0; i < 4; ++i) pts.push_back(a + Eigen::Vector3d(0, 0, i * 0.0005));  // 4 points: each has 3 neighbours
  for (int i = 0; i < 3; ++i) pts.push_back(b + Eigen::Vector3d(0, 0, i * 0.0005));  // 3 points: each has 2
  const PointCloud c = FromPoints(pts);
  const auto kept = DensityFilterIndices(c, 0.002, 3);
  EXPECT_EQ(kept.size(), 25u + 4u);
  for (std::size_t i : kept) EXPECT_LT(c.points[i].x(), 1.5);
  EXPECT_EQ(DensityFilterIndices(c, 0.002, 0).size(), pts.size());  // 0 = off
}

TEST(FilterStepsTest, StatisticalOutlierRemovalDropsTheFarPoint) {
  std::vector<Eigen::Vector3d> pts = Patch(Eigen::Vector3d::Zero(), 20, 0.002);
  pts.push_back(Eigen::Vector3d(0.02, 0.02, 0.05));
  const auto kept = StatisticalOutlierIndices(FromPoints(pts), 10, 2.0);
  EXPECT_EQ(kept.size(), 400u);
  EXPECT_EQ(kept.back(), 399u);
}

TEST(FilterStepsTest, EuclideanClustersLargestFirst) {
  std::vector<Eigen::Vector3d> pts = Patch(Eigen::Vector3d(0.1, 0, 0), 5, 0.005);    // 25 points
  auto big = Patch(Eigen::Vector3d::Zero(), 8, 0.005);                                  // 64 points
  pts.insert(pts.end(), big.begin(), big.end());
  pts.push_back(Eigen::Vector3d(0.5, 0.5, 0.5));                                        // a lone point
  const PointCloud c = FromPoints(pts);
  auto clusters = EuclideanClusters(c, 0.006, 2, 1000);
  ASSERT_EQ(clusters.size(), 2u);
  EXPECT_EQ(clusters[0].size(), 64u);
  EXPECT_EQ(clusters[0].front(), 25u);
  EXPECT_EQ(clusters[1].size(), 25u);
  // A tolerance below the spacing splits everything; max_points drops the big patch.
  EXPECT_EQ(EuclideanClusters(c, 0.004, 2, 1000).size(), 0u);
  EXPECT_EQ(EuclideanClusters(c, 0.006, 2, 30).size(), 1u);
}

TEST(FilterStepsTest, ChooseClusterByPointAndBox) {
  std::vector<PointCloud> clusters = {FromPoints(Patch(Eigen::Vector3d::Zero(), 6, 0.01)),
                                      FromPoints(Patch(Eigen::Vector3d(1, 0, 0), 4, 0.01))};
  FilterOptions o;
  EXPECT_EQ(*ChooseCluster(clusters, o), 0u);
  o.choice = ClusterChoice::kNearest;
  o.near_point = Eigen::Vector3d(0.9, 0, 0);
  EXPECT_EQ(*ChooseCluster(clusters, o), 1u);
  o.choice = ClusterChoice::kInBox;
  o.choice_box_min = Eigen::Vector3d(0.99, -1, -1);
  o.choice_box_max = Eigen::Vector3d(2, 1, 1);
  EXPECT_EQ(*ChooseCluster(clusters, o), 1u);
  o.choice_box_min = Eigen::Vector3d(5, 5, 5);
  o.choice_box_max = Eigen::Vector3d(6, 6, 6);
  EXPECT_EQ(ChooseCluster(clusters, o).status().code(), StatusCode::kInfeasible);
  EXPECT_EQ(ChooseCluster({}, FilterOptions{}).status().code(), StatusCode::kInfeasible);
}

}  // namespace
}  // namespace sq::filter_steps_test
