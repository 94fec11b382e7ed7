// FitSuperquadric on synthetic partial views with known truth: sizes, Chamfer distance of the full
// surfaces, invariance to units and frame, both solvers, the candidates' start, degenerate inputs,
// the JSON document.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "sq/eval/accuracy_scenes.h"
#include "sq/eval/synthetic_view.h"
#include "sq/fit/fit.h"
#include "sq/metrics/metrics.h"

namespace sq::fit_test {
namespace {

struct Case {
  const char* name;
  Vector3d size;
  Eigen::Vector2d epsilon;
  Vector3d rpy;
  Vector3d camera;
};

// A small deterministic set: one of each exponent family, posed, seen 0.3-0.5 m away.
const Case kCases[] = {
    {"box", Vector3d(0.05, 0.04, 0.03), Eigen::Vector2d(0.1, 0.1), Vector3d(0.4, -0.3, 0.8), Vector3d(0.2, 0.15, -0.3)},
    {"cylinder", Vector3d(0.035, 0.035, 0.07), Eigen::Vector2d(0.1, 1.0), Vector3d(1.2, 0.2, -0.4),
     Vector3d(-0.1, 0.25, -0.3)},
    {"ellipsoid", Vector3d(0.06, 0.04, 0.03), Eigen::Vector2d(1.0, 1.0), Vector3d(-0.5, 0.7, 0.1),
     Vector3d(0.3, -0.1, -0.3)},
    {"rounded", Vector3d(0.045, 0.03, 0.06), Eigen::Vector2d(0.5, 0.5), Vector3d(0.2, 0.9, 2.0),
     Vector3d(0.0, -0.3, -0.35)},
};

Superquadric Truth(const Case& c) {
  Superquadric s;
  s.size = c.size;
  s.epsilon = c.epsilon;
  s.rotation = RotationFromRpy(c.rpy);
  s.center = Vector3d(0.01, -0.02, 0.03);
  return s;
}

PointCloud View(const Case& c, std::size_t points, double noise_m, double outliers, std::uint64_t seed = 5) {
  PartialViewOptions v;
  v.camera_position = Truth(c).center + c.camera;
  v.num_points = points;
  v.noise_sigma_m = noise_m;
  v.outlier_fraction = outliers;
  v.seed = seed;
  return MakePartialView(Truth(c), v).cloud;
}

double ChamferMm(const Superquadric& a, const Superquadric& b) {
  return 1e3 * SuperquadricChamfer(a, b, 4000, 20000).symmetric;
}

// The fitted semi-axis along each true axis: the fitted axis most parallel to it.
Vector3d SizesAlongTruthAxes(const Superquadric& fit, const Superquadric& truth) {
  Vector3d out;
  for (int k = 0; k < 3; ++k) {
    Eigen::Index best;
    (fit.rotation.transpose() * truth.rotation.col(k)).cwiseAbs().maxCoeff(&best);
    out[k] = fit.size[best];
  }
  return out;
}

// The default options with `change` applied must be refused as a bad argument.
template <typename Change>
void ExpectRejected(const char* what, Change change) {
  FitOptions o;
  change(o);
  EXPECT_EQ(ValidateFitOptions(o).code(), StatusCode::kInvalidArgument) << what;
}

TEST(Fit, DefaultOptionsValidate) { EXPECT_TRUE(ValidateFitOptions(FitOptions{}).ok()); }

TEST(Fit, RejectsBadOptions) {
  ExpectRejected("loss.scale 0", [](FitOptions& o) { o.loss.scale = 0.0; });
  ExpectRejected("sampling.max_points 5", [](FitOptions& o) { o.sampling.max_points = 5; });
  ExpectRejected("exponents.min above exponents.max", [](FitOptions& o) {
    o.exponents.min = 1.5;
    o.exponents.max = 1.0;
  });
  ExpectRejected("candidates.start_epsilon1 0", [](FitOptions& o) { o.candidates.start_epsilon1 = 0.0; });
  ExpectRejected("candidates.start_epsilon2 2", [](FitOptions& o) { o.candidates.start_epsilon2 = 2.0; });
  EXPECT_FALSE(ParseFitCost("volume").ok());
  EXPECT_EQ(*ParseFitSolver("ipopt"), FitSolver::kIpopt);
}

TEST(Fit, CleanViewsRecoverSizesAndSurface) {
  for (const Case& c : kCases) {
    const Superquadric truth = Truth(c);
    auto fit = FitSuperquadric(View(c, 1000, 0.0, 0.0));
    ASSERT_TRUE(fit.ok()) << c.name << ": " << fit.status().message();
    const Vector3d sizes = SizesAlongTruthAxes(fit->superquadric, truth);
    EXPECT_LT((sizes - truth.size).cwiseAbs().maxCoeff(), 0.002) << c.name << " sizes " << sizes.transpose();
    EXPECT_LT(ChamferMm(fit->superquadric, truth), 1.0) << c.name;
    EXPECT_EQ(fit->points_in, 1000u);
    EXPECT_EQ(fit->points_used, 1000u);
    EXPECT_GE(fit->restarts, 3);
  }
}

TEST(Fit, NoisyAndOutlierViewsStayClose) {
  // 2 mm noise, and 10 % uniform outliers, on the four shapes: the median over them must stay a
  // few mm (a fit that ignores the problem is tens of mm off); docs/results.md has the full table.
  std::vector<double> noisy_mm, outlier_mm;
  for (const Case& c : kCases) {
    const Superquadric truth = Truth(c);
    auto noisy = FitSuperquadric(View(c, 1000, 0.002, 0.0));
    auto outliers = FitSuperquadric(View(c, 1000, 0.0, 0.1));
    ASSERT_TRUE(noisy.ok() && outliers.ok());
    noisy_mm.push_back(ChamferMm(noisy->superquadric, truth));
    outlier_mm.push_back(ChamferMm(outliers->superquadric, truth));
  }
  std::sort(noisy_mm.begin(), noisy_mm.end());
  std::sort(outlier_mm.begin(), outlier_mm.end());
  EXPECT_LT(0.5 * (noisy_mm[1] + noisy_mm[2]), 5.0) << noisy_mm[0] << " " << noisy_mm[1] << " " << noisy_mm[2]
                                                      << " " << noisy_mm[3];
  EXPECT_LT(0.5 * (outlier_mm[1] + outlier_mm[2]), 3.0) << outlier_mm[0] << " " << outlier_mm[1] << " "
                                                          << outlier_mm[2] << " " << outlier_mm[3];
  EXPECT_LT(noisy_mm[3], 15.0);
  EXPECT_LT(outlier_mm[3], 15.0);
}

// A cylinder seen from its side, 2 mm noise (fit_accuracy_bench seeds=2 and 5, cylinder_4: 80 x
// 50 x 40 mm, e = (0.1, 1)). From the default ellipsoid start (1, 1) every candidate settles on a
// box-like solid lying across the cylinder's axis (e2 = 0.10, 4.4 and 7.0 mm), a worse fit of the
// points than the truth; from (0.5, 1), half-way to flat ends, the cylinder is found.
TEST(Fit, CandidatesStartHalfWayToFlatEnds) {
  for (std::uint64_t seed : {2u, 5u}) {
    const AccuracyScene scene = AccuracyBenchScenes(seed)[17];
    ASSERT_EQ(scene.name, "cylinder_4");
    const PointCloud cloud = AccuracyBenchView(scene, 1000, 0.002).cloud;
    FitOptions o;
    o.coverage.viewpoint = scene.camera;
    // The (1, 1) start alone: the pinched starts find the cylinder too (1.6 and 1.3 mm).
    o.candidates.pinched_start = 0.0;
    auto ellipsoid = FitSuperquadric(cloud, o);
    o.candidates.start_epsilon1 = 0.5;
    auto half_way = FitSuperquadric(cloud, o);
    ASSERT_TRUE(half_way.ok() && ellipsoid.ok());
    const double with = 1e3 * SuperquadricChamfer(half_way->superquadric, scene.truth, 4000, 20000).symmetric;
    const double without = 1e3 * SuperquadricChamfer(ellipsoid->superquadric, scene.truth, 4000, 20000).symmetric;
    SCOPED_TRACE("seed " + std::to_string(seed) + ": " + std::to_string(without) + " -> " + std::to_string(with) +
                 " mm");
    EXPECT_GT(without, 4.0);
    EXPECT_LT(ellipsoid->superquadric.epsilon[1], 0.3);  // a square cross-section
    EXPECT_LT(with, 2.5);
    EXPECT_GT(half_way->superquadric.epsilon[1], 0.7);  // round
    EXPECT_LT(half_way->superquadric.epsilon[0], 0.3);  // flat ends
  }
}

TEST(Fit, MillimetreCloudGivesTheSameShapeScaled) {
  const Case& c = kCases[3];
  PointCloud metres = View(c, 800, 0.001, 0.0);
  PointCloud millimetres = metres;
  for (Vector3d& p : millimetres.points) p *= 1000.0;
  auto a = FitSuperquadric(metres);
  auto b = FitSuperquadric(millimetres);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_LT((b->superquadric.size / 1000.0 - a->superquadric.size).norm(), 1e-6);
  EXPECT_LT((b->superquadric.center / 1000.0 - a->superquadric.center).norm(), 1e-6);
  EXPECT_LT((b->superquadric.epsilon - a->superquadric.epsilon).norm(), 1e-5);
  EXPECT_LT(RotationAngleBetween(a->superquadric.rotation, b->superquadric.rotation), 1e-4);
  EXPECT_NEAR(b->scale_m, 1000.0 * a->scale_m, 1e-6 * b->scale_m);
}

TEST(Fit, RotatedAndShiftedCloudGivesTheSameSurface) {
  const Case& c = kCases[0];
  const PointCloud cloud = View(c, 800, 0.0, 0.0);
  const Matrix3d turn = RotationFromRpy(Vector3d(0.7, -1.1, 2.3));
  const Vector3d shift(1.5, -3.0, 0.25);
  PointCloud moved = cloud;
  for (Vector3d& p : moved.points) p = turn * p + shift;
  auto a = FitSuperquadric(cloud);
  auto b = FitSuperquadric(moved);
  ASSERT_TRUE(a.ok() && b.ok());
  Superquadric back = b->superquadric;
  back.center = turn.transpose() * (back.center - shift);
  back.rotation = turn.transpose() * back.rotation;
  // The same solid: same centre, exponents and sizes along the same axes (1e-5 m: rounding only).
  EXPECT_LT((back.center - a->superquadric.center).norm(), 1e-5);
  EXPECT_LT((back.epsilon - a->superquadric.epsilon).norm(), 1e-4);
  EXPECT_LT((SizesAlongTruthAxes(back, a->superquadric) - a->superquadric.size).norm(), 1e-5);
}

TEST(Fit, EverySolverAndAllCostFormsFitACleanView) {
  const Case& c = kCases[2];
  const Superquadric truth = Truth(c);
  const PointCloud cloud = View(c, 600, 0.0, 0.0);
  for (FitSolver solver : {FitSolver::kIpopt, FitSolver::kCeres, FitSolver::kLm}) {
    for (FitCost cost : {FitCost::kFe1, FitCost::kEq2, FitCost::kRadial, FitCost::kEuclidean}) {
      FitOptions o;
      o.solve.solver = solver;
      o.solve.cost = cost;
      auto fit = FitSuperquadric(cloud, o);
      ASSERT_TRUE(fit.ok()) << FitSolverName(solver) << " " << FitCostName(cost);
      EXPECT_LT(ChamferMm(fit->superquadric, truth), 1.0) << FitSolverName(solver) << " " << FitCostName(cost);
      EXPECT_EQ(fit->solver, solver);
      EXPECT_TRUE(fit->converged) << fit->status;
    }
  }
}

TEST(Fit, PriorsBoundTheExponents) {
  const PointCloud cloud = View(kCases[3], 500, 0.0, 0.0);
  for (FitPrior prior : {FitPrior::kBox, FitPrior::kCylinder, FitPrior::kSphere}) {
    FitOptions o;
    o.exponents.prior = prior;
    auto fit = FitSuperquadric(cloud, o);
    ASSERT_TRUE(fit.ok()) << FitPriorName(prior);
    const Eigen::Vector2d e = fit->superquadric.epsilon;
    if (prior == FitPrior::kBox) EXPECT_TRUE(e.maxCoeff() <= 0.6 + 1e-9 && e.minCoeff() >= 0.05 - 1e-9) << e;
    if (prior == FitPrior::kCylinder) EXPECT_TRUE(e[0] <= 0.3 + 1e-9 && e[1] >= 0.8 - 1e-9 && e[1] <= 1.2 + 1e-9) << e;
    if (prior == FitPrior::kSphere) EXPECT_LT((e - Eigen::Vector2d(1.0, 1.0)).norm(), 1e-5) << e;
  }
}

TEST(Fit, DownsamplesDeterministically) {
  const PointCloud cloud = View(kCases[1], 3000, 0.001, 0.0);
  FitOptions o;
  o.sampling.max_points = 500;
  auto a = FitSuperquadric(cloud, o);
  auto b = FitSuperquadric(cloud, o);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->points_in, 3000u);
  EXPECT_EQ(a->points_used, 500u);
  EXPECT_EQ(a->superquadric.size, b->superquadric.size);
  EXPECT_EQ(a->superquadric.center, b->superquadric.center);
  EXPECT_EQ(a->iterations, b->iterations);
}

TEST(Fit, RejectsDegenerateClouds) {
  auto code = [](const std::vector<Vector3d>& pts) {
    PointCloud c;
    c.points = pts;
    auto fit = FitSuperquadric(c);
    return fit.ok() ? StatusCode::kOk : fit.status().code();
  };
  std::vector<Vector3d> few(10, Vector3d(0.1, 0.2, 0.3));
  for (int i = 0; i < 10; ++i) few[i].x() += 0.01 * i;
  EXPECT_EQ(code(few), StatusCode::kInvalidInput);
  EXPECT_EQ(code(std::vector<Vector3d>(50, Vector3d(0.1, 0.2, 0.3))), StatusCode::kInvalidInput);
  std::vector<Vector3d> line, plane;
  for (int i = 0; i < 50; ++i) {
    line.push_back(Vector3d(0.1, 0.2, 0.3) + 0.001 * i * Vector3d(1, 2, 3));
    plane.push_back(Vector3d(0.001 * (i % 7), 0.002 * (i / 7), 0.5));
  }
  EXPECT_EQ(code(line), StatusCode::kInvalidInput);
  EXPECT_EQ(code(plane), StatusCode::kInvalidInput);
  EXPECT_NE(ValidateFitCloud(plane).message().find("planar"), std::string::npos);
  EXPECT_NE(ValidateFitCloud(line).message().find("collinear"), std::string::npos);
}

TEST(Fit, JsonCarriesTheContractFields) {
  auto fit = FitSuperquadric(View(kCases[0], 300, 0.0, 0.0));
  ASSERT_TRUE(fit.ok());
  const nlohmann::json j = fit->ToJson();
  for (const char* k : {"size", "epsilon", "center", "rotation", "quaternion_xyzw", "rpy"})
    EXPECT_TRUE(j["superquadric"].contains(k)) << k;
  for (const char* k : {"solver", "status", "cost", "iterations", "time_ms", "points_in", "points_used", "restarts"})
    EXPECT_TRUE(j["fit"].contains(k)) << k;
  EXPECT_EQ(j["fit"]["solver"], "lm");
  EXPECT_EQ(j["fit"]["points_used"], 300);
}

}  // namespace
}  // namespace sq::fit_test

namespace sq::fit_test {
namespace {

// The mixture outlier model (FitOptions::robust) on 40 % uniform outliers around a clean
// surface: the fit stays within a few mm and the mixture's own estimates are right (a clean
// surface: sigma well below 1 mm; an outlier share and inlier weights near the true 40 % / 60 %
// of the points left after the sparse-point rejection).
TEST(FitRobust, FortyPercentOutliers) {
  std::vector<double> mm;
  for (const Case& c : kCases) {
    const Superquadric truth = Truth(c);
    FitOptions o;
    o.robust.enabled = true;
    auto fit = FitSuperquadric(View(c, 1000, 0.0, 0.4), o);
    ASSERT_TRUE(fit.ok()) << c.name << ": " << fit.status().message();
    mm.push_back(ChamferMm(fit->superquadric, truth));
    EXPECT_LT(fit->mixture_sigma, 0.0005) << c.name;
    EXPECT_GT(fit->mixture_outlier_share, 0.1) << c.name;
    EXPECT_LT(fit->mixture_outlier_share, 0.5) << c.name;
    EXPECT_GT(fit->inlier_weight_share, 0.5) << c.name;
    EXPECT_LT(fit->inlier_weight_share, 0.9) << c.name;
    EXPECT_EQ(fit->outlier_model, "mixture");
    const nlohmann::json j = fit->ToJson();
    EXPECT_EQ(j["fit"]["outlier_model"], "mixture");
    EXPECT_TRUE(j["fit"].contains("inlier_weight_share") && j["fit"].contains("mixture_sigma_m"));
  }
  std::sort(mm.begin(), mm.end());
  EXPECT_LT(0.5 * (mm[1] + mm[2]), 1.0) << mm[0] << " " << mm[1] << " " << mm[2] << " " << mm[3];
  // The box was 8.8 mm before the dense-core start (FitOptions::robust.core_factor).
  EXPECT_LT(mm[3], 2.0) << mm[0] << " " << mm[1] << " " << mm[2] << " " << mm[3];
}

// Views where the start from all the points left by the sparse rejection led every candidate
// into a wrong basin (box 8.8 mm, cylinder 15.7 mm with robust_core_factor = 0): the start from
// the dense core reaches the true shape, and the core was used (not the fallback below its share).
TEST(FitRobust, DenseCoreStartEscapesTheOutliersBasin) {
  const std::pair<int, std::uint64_t> views[] = {{0, 5}, {1, 6}};  // kCases index, view seed
  for (const auto& [k, seed] : views) {
    const Case& c = kCases[k];
    FitOptions o;
    o.robust.enabled = true;
    auto fit = FitSuperquadric(View(c, 1000, 0.0, 0.4, seed), o);
    ASSERT_TRUE(fit.ok()) << c.name << ": " << fit.status().message();
    EXPECT_LT(ChamferMm(fit->superquadric, Truth(c)), 1.5) << c.name;
    const Vector3d sizes = SizesAlongTruthAxes(fit->superquadric, Truth(c));
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(sizes[a], c.size[a], 0.002) << c.name << " axis " << a;
  }
}

TEST(FitRobust, RejectsBadCoreOptions) {
  ExpectRejected("robust.core_factor 1", [](FitOptions& o) { o.robust.core_factor = 1.0; });
  ExpectRejected("robust.core_min_share 1", [](FitOptions& o) { o.robust.core_min_share = 1.0; });
  ExpectRejected("robust.core_neighbours 0", [](FitOptions& o) { o.robust.core_neighbours = 0; });
  ExpectRejected("robust.switch_points 10", [](FitOptions& o) { o.robust.switch_points = 10; });
  // Off: the neighbour count is then unused, but still checked.
  ExpectRejected("robust.core_neighbours 0, core off", [](FitOptions& o) {
    o.robust.core_neighbours = 0;
    o.robust.core_factor = 0.0;
  });
}

}  // namespace
}  // namespace sq::fit_test
