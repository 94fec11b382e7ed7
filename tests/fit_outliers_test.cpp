// Outliers anywhere in the view's box and the e2 -> 2 "diamond" (FitOptions::sparse,
// FitOptions::candidates.diamond_epsilon2): numbers a wrong implementation misses.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "../lib/fit/src/fit_problem.h"
#include "sq/eval/accuracy_scenes.h"
#include "sq/eval/synthetic_view.h"
#include "sq/fit/fit.h"
#include "sq/metrics/metrics.h"

namespace sq::fit_outliers_test {
namespace {

double ChamferMm(const Superquadric& a, const Superquadric& b) {
  return 1e3 * SuperquadricChamfer(a, b, 4000, 20000).symmetric;
}

// The fitted semi-axis along each true axis (the fitted axis most parallel to it) and the least
// |cosine| between a true axis and its fitted one (1: the poses' axes agree).
Vector3d SizesAlongTruthAxes(const Superquadric& fit, const Superquadric& truth, double* least_cosine) {
  Vector3d out;
  *least_cosine = 1.0;
  for (int k = 0; k < 3; ++k) {
    Eigen::Index best;
    const double c = (fit.rotation.transpose() * truth.rotation.col(k)).cwiseAbs().maxCoeff(&best);
    out[k] = fit.size[best];
    *least_cosine = std::min(*least_cosine, c);
  }
  return out;
}

Superquadric Box() {
  Superquadric s;
  s.size = Vector3d(0.05, 0.04, 0.03);
  s.epsilon = Eigen::Vector2d(0.1, 0.1);
  s.rotation = RotationFromRpy(Vector3d(0.4, -0.3, 0.8));
  s.center = Vector3d(0.01, -0.02, 0.03);
  return s;
}

PartialView BoxView(double outliers, std::uint64_t seed) {
  PartialViewOptions v;
  v.camera_position = Box().center + Vector3d(0.2, 0.15, -0.3);
  v.num_points = 1000;
  v.outlier_fraction = outliers;
  v.seed = seed;
  return MakePartialView(Box(), v);
}

// 20 % outliers uniform in the view's box grown by 25 % (inside and behind the box too), default
// options, no camera: the semi-axes within 3 mm and the surface within 2 mm on three views.
TEST(FitOutliers, BoxWithTwentyPercentBoxOutliers) {
  for (std::uint64_t seed : {5u, 6u, 7u}) {
    const auto fit = FitSuperquadric(BoxView(0.2, seed).cloud);
    ASSERT_TRUE(fit.ok()) << fit.status().message();
    double cosine = 0.0;
    const Vector3d sizes = SizesAlongTruthAxes(fit->superquadric, Box(), &cosine);
    EXPECT_LT((sizes - Box().size).cwiseAbs().maxCoeff(), 0.003) << "seed " << seed << ": " << 1e3 * sizes.transpose();
    EXPECT_LT(ChamferMm(fit->superquadric, Box()), 2.0) << "seed " << seed;
    EXPECT_GT(fit->sparse_dropped, 120u) << "seed " << seed;  // of the 200 outliers
  }
}

// Five dense blobs of 20 points each, 4 mm spread, placed off the box: dense enough to pass the
// sparse test, each a small connected component of its own, dropped (and none of the surface).
TEST(FitOutliers, SmallComponentsAreDropped) {
  PartialView view = BoxView(0.0, 5);
  std::vector<Vector3d>& p = view.cloud.points;
  const std::size_t surface = p.size();
  std::mt19937_64 rng(3);
  std::normal_distribution<double> gauss;
  const Vector3d camera = Box().center + Vector3d(0.2, 0.15, -0.3);
  const Vector3d toward = (camera - Box().center).normalized();
  const Vector3d side = toward.unitOrthogonal();
  const Vector3d centres[5] = {Box().center + 0.09 * toward, Box().center - 0.1 * toward,
                               Box().center + 0.09 * side, Box().center - 0.09 * side,
                               Box().center + 0.08 * toward.cross(side)};
  for (const Vector3d& c : centres)
    for (int i = 0; i < 20; ++i) p.push_back(c + 0.004 * Vector3d(gauss(rng), gauss(rng), gauss(rng)));
  const std::vector<bool> sparse_only = internal::OutlierPoints(p, 8, 3.0, 0.0);
  const std::vector<bool> drop = internal::OutlierPoints(p, 8, 3.0, 0.05);
  std::size_t blob_sparse = 0, blob_dropped = 0, surface_dropped = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (i < surface) surface_dropped += drop[i] ? 1 : 0;
    else {
      blob_sparse += sparse_only[i] ? 1 : 0;
      blob_dropped += drop[i] ? 1 : 0;
    }
  }
  EXPECT_LT(blob_sparse, 50u);  // the sparse test alone keeps most of the blobs
  EXPECT_EQ(blob_dropped, 100u);
  EXPECT_LT(surface_dropped, 10u);
  FitOptions components_off;
  components_off.sparse.min_component_share = 0.0;
  const auto fit = FitSuperquadric(view.cloud);
  const auto fit_off = FitSuperquadric(view.cloud, components_off);
  ASSERT_TRUE(fit.ok() && fit_off.ok());
  const double mm = ChamferMm(fit->superquadric, Box()), mm_off = ChamferMm(fit_off->superquadric, Box());
  EXPECT_LT(mm, 1.0);
  EXPECT_GT(mm_off, mm + 0.5);
}

// A box the candidates' 200 points mistake for a 45 degree "diamond" (fit_generators_bench random
// view 12 at 2 mm noise: 60 x 30 x 90 mm, e = (0.1, 0.1); the final model reaches e2 = 1.9 with
// the turned alternative off): the turned alternative's final solve wins, e2 stays a box's and the
// model's axes are the box's. With the Ceres solver: the lm solver's candidates find the box on
// this view without the turned alternative (2.4 mm).
TEST(FitOutliers, TurnedBoxKeepsBoxExponentsAndTurnsThePose) {
  const AccuracyScene scene = AccuracyBenchScenes(2001)[12];
  PartialViewOptions v;
  v.camera_position = scene.camera;
  v.num_points = 1000;
  v.noise_sigma_m = 0.002;
  v.seed = scene.view_seed;
  const PointCloud cloud = MakePartialView(scene.truth, v).cloud;
  FitOptions on;
  on.solve.solver = FitSolver::kCeres;
  FitOptions off = on;
  off.candidates.diamond_epsilon2 = 2.0;
  const auto diamond = FitSuperquadric(cloud, off);
  const auto fit = FitSuperquadric(cloud, on);
  ASSERT_TRUE(diamond.ok() && fit.ok());
  EXPECT_GT(diamond->superquadric.epsilon[1], 1.5);
  EXPECT_GT(ChamferMm(diamond->superquadric, scene.truth), 8.0);
  EXPECT_TRUE(fit->diamond_solved);
  EXPECT_LE(fit->superquadric.epsilon[1], 1.0);
  double cosine = 0.0;
  const Vector3d sizes = SizesAlongTruthAxes(fit->superquadric, scene.truth, &cosine);
  EXPECT_GT(cosine, 0.97);  // a diamond's axes are 45 degrees off: cosine 0.71
  EXPECT_LT((sizes - scene.truth.size).cwiseAbs().maxCoeff(), 0.005) << 1e3 * sizes.transpose();
  EXPECT_LT(ChamferMm(fit->superquadric, scene.truth), 3.0);
}

TEST(FitOutliers, RejectsBadOptions) {
  FitOptions o;
  o.sparse.min_component_share = 1.0;
  EXPECT_EQ(ValidateFitOptions(o).code(), StatusCode::kInvalidArgument);
  o = FitOptions{};
  o.candidates.diamond_epsilon2 = 1.0;
  EXPECT_EQ(ValidateFitOptions(o).code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace sq::fit_outliers_test
