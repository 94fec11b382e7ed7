// The no-truth judgement of a fit against its cloud (sq/eval/fit_check.h): the surface distance
// against exact cases and dense surface samples, the lowest point against sq-fit's support
// function, and the rule on synthetic clouds that must pass and must fail.
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "sq/eval/fit_check.h"
#include "sq/fit/fit_support.h"
#include "sq/metrics/metrics.h"
#include "test_support.h"

namespace sq::fit_check_test {
namespace {

Superquadric Sphere(double r, const Vector3d& c) {
  Superquadric s;
  s.size = Vector3d::Constant(r);
  s.center = c;
  return s;
}

Superquadric Posed(const Vector3d& size, double e1, double e2, const Vector3d& c, const Vector3d& axis, double angle) {
  Superquadric s;
  s.size = size;
  s.epsilon = {e1, e2};
  s.center = c;
  s.rotation = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  return s;
}

TEST(FitCheck, SurfaceDistanceExactCases) {
  const Superquadric ball = Sphere(0.04, Vector3d(0.1, -0.2, 0.3));
  for (const Vector3d& d : {Vector3d(1, 0, 0), Vector3d(0.3, -0.5, 0.8), Vector3d(-1, -1, -1)}) {
    const Vector3d u = d.normalized();
    EXPECT_NEAR(SurfaceDistance(ball, ball.center + 0.05 * u), 0.01, 1e-7);
    EXPECT_NEAR(SurfaceDistance(ball, ball.center + 0.037 * u), -0.003, 1e-7);
  }
  EXPECT_NEAR(SurfaceDistance(ball, ball.center), -0.04, 1e-7);
  // A box-like shape: beyond the middle of a face, the distance is along the face's normal; beside
  // a face, off its middle, the radial distance overstates it and the true distance does not.
  const Superquadric box = Posed(Vector3d(0.03, 0.05, 0.1), 0.1, 0.1, Vector3d(0.2, 0, 0), Vector3d(0, 0, 1), 0.4);
  const Vector3d x = box.rotation.col(0), y = box.rotation.col(1), z = box.rotation.col(2);
  EXPECT_NEAR(SurfaceDistance(box, box.center + 0.034 * x), 0.004, 1e-6);
  EXPECT_NEAR(SurfaceDistance(box, box.center + 0.034 * x + 0.02 * y + 0.05 * z), 0.004, 1e-5);
  const Vector3d off = box.ObjectFromWorld(box.center + 0.034 * x + 0.02 * y + 0.05 * z);
  EXPECT_GT(RadialDistance(box.size, box.epsilon, off), 0.0045);
  // An ellipsoid beyond the end of its short axis.
  const Superquadric egg = Posed(Vector3d(0.02, 0.04, 0.06), 1.0, 1.0, Vector3d::Zero(), Vector3d(1, 1, 0), 1.0);
  EXPECT_NEAR(SurfaceDistance(egg, 0.025 * egg.rotation.col(0)), 0.005, 1e-7);
}

// Against the nearest of 400,000 surface samples: never farther than the sample (every candidate
// is a surface point), and within the sampling floor of it.
TEST(FitCheck, SurfaceDistanceMatchesDenseSamples) {
  for (const Superquadric& s : {Posed(Vector3d(0.03, 0.05, 0.08), 0.2, 0.6, Vector3d(0.1, 0, -0.1), Vector3d(1, 2, 3), 0.7),
                                Posed(Vector3d(0.04, 0.02, 0.03), 1.5, 0.3, Vector3d::Zero(), Vector3d(0, 1, 0), 2.0),
                                Posed(Vector3d(0.05, 0.05, 0.02), 0.1, 1.0, Vector3d(0, 0.2, 0), Vector3d(1, 0, 0), 0.3)}) {
    const auto samples = SampleSurfaceUniform(s, 400000, 3);
    std::mt19937_64 rng(5);
    std::normal_distribution<double> noise(0.0, 0.006);
    std::vector<Vector3d> queries;
    for (const auto& p : SampleSurfaceUniform(s, 300, 11)) queries.push_back(p + Vector3d(noise(rng), noise(rng), noise(rng)));
    const auto nearest = NearestNeighbourDistances(samples, queries);
    double worst_gap = 0.0;
    for (std::size_t i = 0; i < queries.size(); ++i) {
      const double d = std::abs(SurfaceDistance(s, queries[i]));
      EXPECT_LE(d, nearest[i] + 1e-7) << i << " shape " << s.size.transpose() << " e " << s.epsilon.transpose()
                                      << " q " << s.ObjectFromWorld(queries[i]).transpose();
      worst_gap = std::max(worst_gap, nearest[i] - d);
    }
    EXPECT_LT(worst_gap, 6e-4);  // the samples' floor: about 0.5 sqrt(area / 400,000) = 0.2 mm
  }
}

TEST(FitCheck, LowestSurfaceHeightMatchesTheFitsSupportFunction) {
  const Plane plane = *PlaneFromCoefficients({0.1, -0.2, 1.0, 0.19});
  for (const Superquadric& s : {Posed(Vector3d(0.03, 0.05, 0.08), 0.2, 0.6, Vector3d(0.1, 0, -0.1), Vector3d(1, 2, 3), 0.7),
                                Posed(Vector3d(0.04, 0.02, 0.03), 1.5, 0.3, Vector3d(0, 0, 0.1), Vector3d(0, 1, 0), 2.0),
                                Posed(Vector3d(0.05, 0.05, 0.02), 0.1, 1.9, Vector3d(0, 0.2, 0), Vector3d(1, 0, 0), 0.3)}) {
    EXPECT_NEAR(LowestSurfaceHeight(s, plane), LowestPointHeight(s, plane), 1e-12);
    double lowest = 1e9;
    for (const auto& p : SampleSurfaceUniform(s, 100000, 2)) lowest = std::min(lowest, plane.SignedDistance(p));
    EXPECT_NEAR(LowestSurfaceHeight(s, plane), lowest, 5e-4);
    EXPECT_LE(LowestSurfaceHeight(s, plane), lowest + 1e-9);
  }
}

// A 4 cm ball seen whole, with 1 mm noise, on the table z = 0.
std::vector<Vector3d> BallCloud(const Superquadric& ball, std::size_t n, double sigma) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<Vector3d> points;
  for (const auto& p : SampleSurfaceUniform(ball, n, 4)) points.push_back(p + Vector3d(noise(rng), noise(rng), noise(rng)));
  return points;
}

TEST(FitCheck, TheTrueBallPasses) {
  const Superquadric ball = Sphere(0.04, Vector3d(-0.3, 0, 0.04));
  const Plane table{Vector3d::UnitZ(), 0.0};
  auto c = CheckFit(ball, BallCloud(ball, 5000, 0.001), table);
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->points, 5000u);
  EXPECT_DOUBLE_EQ(c->near_share, 1.0);
  EXPECT_NEAR(c->mean_distance_m, 0.001 * std::sqrt(2.0 / M_PI), 1e-4);  // E|N(0, s)| along the normal
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(c->extent_ratio[i], 1.0, 0.02) << i;
  EXPECT_NEAR(*c->lowest_point_height_m, 0.0, 1e-12);
  EXPECT_TRUE(c->plausible);
  EXPECT_TRUE(c->failed.empty());
  const auto j = c->ToJson();
  EXPECT_TRUE(j["plausible"].get<bool>());
  EXPECT_TRUE(j["support_ok"].get<bool>());
  EXPECT_EQ(j["best_seen_extent_ratio"].size(), 2u);
}

// Half a ball seen from +x: the two best-seen axes are y and z, both ratios 1; x is the depth.
TEST(FitCheck, AHalfViewIsJudgedOnTheAxesAcrossTheView) {
  const Superquadric ball = Sphere(0.04, Vector3d::Zero());
  std::vector<Vector3d> front;
  for (const auto& p : BallCloud(ball, 6000, 0.0005))
    if (p.x() > 0.0) front.push_back(p);
  auto c = CheckFit(ball, front, std::nullopt);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->best_seen_axes[0] + c->best_seen_axes[1], 3);  // y and z
  EXPECT_NEAR(c->extent_ratio[0], 2.0, 0.05);
  EXPECT_NEAR(c->extent_ratio[1], 1.0, 0.02);
  EXPECT_NEAR(c->extent_ratio[2], 1.0, 0.02);
  EXPECT_TRUE(c->plausible);
  EXPECT_FALSE(c->support_ok.has_value());
  EXPECT_TRUE(c->ToJson()["lowest_point_height_m"].is_null());
}

TEST(FitCheck, WrongModelsFailTheRule) {
  const Superquadric ball = Sphere(0.04, Vector3d(0, 0, 0.04));
  const auto cloud = BallCloud(ball, 4000, 0.001);
  const Plane table{Vector3d::UnitZ(), 0.0};
  // Too big: the points are 2 cm inside, the model 1.5 x the cloud.
  auto big = CheckFit(Sphere(0.06, ball.center), cloud, std::nullopt);
  ASSERT_TRUE(big.ok());
  EXPECT_LT(big->near_share, 0.01);
  EXPECT_NEAR(big->extent_ratio[0], 1.515, 0.03);
  EXPECT_FALSE(big->near_ok);
  EXPECT_FALSE(big->extent_ok);
  EXPECT_FALSE(big->plausible);
  EXPECT_EQ(big->failed.size(), 3u);  // the share and both best-seen ratios
  // An egg 16 cm tall fitted 22 cm tall: the ratio along z is 0.22 / (0.99 x 0.16).
  Superquadric egg = ball;
  egg.size.z() = 0.08;
  Superquadric tall = egg;
  tall.size.z() = 0.11;
  auto t = CheckFit(tall, BallCloud(egg, 4000, 0.001), std::nullopt);
  ASSERT_TRUE(t.ok());
  EXPECT_NEAR(t->extent_ratio[2], 1.39, 0.03);
  EXPECT_FALSE(t->extent_ok);
  EXPECT_FALSE(t->plausible);
  // Floating 1 cm above the table: the support rule fails alone.
  Superquadric floating = ball;
  floating.center.z() += 0.01;
  FitCheckOptions loose;
  loose.distance_m = 0.02;
  auto f = CheckFit(floating, cloud, table, loose);
  ASSERT_TRUE(f.ok());
  EXPECT_NEAR(*f->lowest_point_height_m, 0.01, 1e-12);
  EXPECT_TRUE(f->near_ok);
  EXPECT_TRUE(f->extent_ok);
  EXPECT_FALSE(*f->support_ok);
  EXPECT_FALSE(f->plausible);
  ASSERT_EQ(f->failed.size(), 1u);
  EXPECT_NE(f->failed[0].find("lowest_point_height_m"), std::string::npos);
  // Shifted 8 mm sideways: about half the points are farther than 5 mm.
  Superquadric shifted = ball;
  shifted.center.x() += 0.008;
  auto s = CheckFit(shifted, cloud, std::nullopt);
  ASSERT_TRUE(s.ok());
  EXPECT_GT(s->near_share, 0.3);
  EXPECT_LT(s->near_share, 0.7);
  EXPECT_FALSE(s->plausible);
}

TEST(FitCheck, BadInputsAreRefused) {
  const Superquadric ball = Sphere(0.04, Vector3d::Zero());
  EXPECT_EQ(CheckFit(ball, {}, std::nullopt).status().code(), StatusCode::kInvalidInput);
  EXPECT_EQ(CheckFit(ball, {Vector3d(NAN, 0, 0)}, std::nullopt).status().code(), StatusCode::kInvalidInput);
  EXPECT_TRUE(ValidateFitCheckOptions({}).ok());
  for (auto bad : {+[](FitCheckOptions* x) { x->min_near_share = 1.5; }, +[](FitCheckOptions* x) { x->min_extent_ratio = 0.0; },
                   +[](FitCheckOptions* x) { x->max_support_gap_m = -0.001; }, +[](FitCheckOptions* x) { x->extent_trim = 0.3; },
                   +[](FitCheckOptions* x) { x->distance_m = NAN; }}) {
    FitCheckOptions x;
    bad(&x);
    EXPECT_EQ(ValidateFitCheckOptions(x).code(), StatusCode::kInvalidArgument);
  }
  FitCheckOptions o;
  o.distance_m = 0.0;
  EXPECT_EQ(CheckFit(ball, {Vector3d::Zero()}, std::nullopt, o).status().code(), StatusCode::kInvalidArgument);
  o = {};
  o.max_extent_ratio = 0.5;
  EXPECT_EQ(CheckFit(ball, {Vector3d::Zero()}, std::nullopt, o).status().code(), StatusCode::kInvalidArgument);
  Superquadric bad = ball;
  bad.size.x() = -1.0;
  EXPECT_EQ(CheckFit(bad, {Vector3d::Zero()}, std::nullopt).status().code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace sq::fit_check_test
