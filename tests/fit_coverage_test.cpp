// The visible-coverage term of FitOptions::coverage.viewpoint (lib/fit/src/fit_coverage.h): exact derivatives
// of the samples and residuals, the term at the truth and off it, noisy views that the viewpoint
// rescues, the PCD VIEWPOINT round trip and sq-fit's --viewpoint.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../lib/fit/src/fit_coverage.h"
#include "../lib/fit/src/fit_grid.h"
#include "sq/eval/accuracy_scenes.h"
#include "sq/eval/scene.h"
#include "sq/eval/synthetic_view.h"
#include "sq/filter/filter.h"
#include "sq/fit/fit.h"
#include "sq/metrics/metrics.h"
#include "sq/io/cloud_io.h"
#include "test_support.h"

namespace sq::fit_coverage_test {
namespace {

FitVector SomeParameters() {
  FitVector x;
  x << 0.8, 0.5, 1.2, 0.3, 0.7, 0.1, -0.2, 0.3, 0.4, -0.3, 0.2;
  return x;
}

TEST(FitCoverage, SampleDerivativesMatchFiniteDifferences) {
  for (const Vector3d& u : {Vector3d(1.0, -0.3, 0.6), Vector3d(-0.9, 1.0, -0.1), Vector3d(0.2, 0.7, -1.0)}) {
    for (double e1 : {0.1, 0.3, 1.0, 1.8}) {
      FitVector x = SomeParameters();
      x[kFitEpsilon] = e1;
      internal::CoverageJacobian j;
      internal::CoverageSample(FitFrame(x), u, &j);
      for (int k = 0; k < kFitParameterCount; ++k) {
        const double h = 1e-6;
        FitVector xp = x, xm = x;
        xp[k] += h;
        xm[k] -= h;
        const Vector3d fd = (internal::CoverageSample(FitFrame(xp), u, nullptr) -
                             internal::CoverageSample(FitFrame(xm), u, nullptr)) / (2 * h);
        EXPECT_LT((fd - j.col(k)).norm(), 1e-6 * std::max(1.0, fd.norm())) << "parameter " << k << " e1 " << e1;
      }
    }
  }
}

TEST(FitCoverage, SampleLiesOnTheSurface) {
  const FitVector x = SomeParameters();
  const Superquadric s = SuperquadricFromFitVector(x);
  for (const Vector3d& u : {Vector3d(1.0, -0.3, 0.6), Vector3d(-0.9, 1.0, -0.1)})
    EXPECT_NEAR(InsideOutside(s, internal::CoverageSample(FitFrame(x), u, nullptr)), 1.0, 1e-9);
}

TEST(FitCoverage, ResidualDerivativesMatchFiniteDifferences) {
  const FitVector x = SomeParameters();
  const Vector3d u(1.0, -0.3, 0.6), target(0.9, 0.4, -0.2);
  const double dead_zone = 0.05, cap = 0.3, share = 0.7;
  FitJacobianRow j;
  const double r = internal::CoverageResidual(FitFrame(x), u, target, dead_zone, cap, share, &j);
  ASSERT_GT(r, 0.0);
  // Beyond the dead zone and under the cap: r = sqrt(share) c d / sqrt(d^2 + c^2), d = |X - q| - d0.
  const double d = (internal::CoverageSample(FitFrame(x), u, nullptr) - target).norm() - dead_zone;
  EXPECT_NEAR(r, std::sqrt(share) * cap * d / std::sqrt(d * d + cap * cap), 1e-12);
  for (int k = 0; k < kFitParameterCount; ++k) {
    const double h = 1e-6;
    FitVector xp = x, xm = x;
    xp[k] += h;
    xm[k] -= h;
    const double fd = (internal::CoverageResidual(FitFrame(xp), u, target, dead_zone, cap, share, nullptr) -
                       internal::CoverageResidual(FitFrame(xm), u, target, dead_zone, cap, share, nullptr)) / (2 * h);
    EXPECT_NEAR(fd, j(k), 1e-6) << "parameter " << k;
  }
  // Inside the dead zone: no residual, no gradient.
  const Vector3d near = internal::CoverageSample(FitFrame(x), u, nullptr) + Vector3d(0.01, 0.0, 0.0);
  EXPECT_EQ(internal::CoverageResidual(FitFrame(x), u, near, dead_zone, cap, share, &j), 0.0);
  EXPECT_EQ(j.norm(), 0.0);
}

// The term in EvaluateFit: zero-ish at the truth of a clean view, growing when the model grows or
// shrinks, bounded by w c^2 however far off the model is.
TEST(FitCoverage, TermIsSmallestNearTheTruthAndBounded) {
  Superquadric truth;
  truth.size = Vector3d(0.8, 0.5, 1.2);
  truth.epsilon = Eigen::Vector2d(0.3, 0.7);
  PartialViewOptions view;
  view.camera_position = Vector3d(0.5, 1.0, -8.0);
  view.num_points = 1000;
  const PartialView pv = MakePartialView(truth, view);
  const double cap = 0.05, weight = 1.0;
  internal::CoverageTerm term(pv.cloud.points, view.camera_position, 6, 3.0, cap, weight);
  internal::FitProblem problem;
  problem.points = &pv.cloud.points;
  problem.coverage = &term;
  FitVector x;
  x << truth.size, truth.epsilon, Vector3d::Zero(), Vector3d::Zero();
  term.Refresh(x);
  EXPECT_GT(term.active_count(), 50u);
  EXPECT_LT(term.active_count(), 150u);  // about half of the 216 samples face the camera
  auto coverage_at = [&](double s) {
    FitVector y = x;
    y.segment<3>(kFitSize) *= s;
    Eigen::VectorXd r;
    internal::EvaluateFit(problem, y, &r, nullptr);
    return r.tail(static_cast<Eigen::Index>(term.active_count())).squaredNorm();
  };
  const double at_truth = coverage_at(1.0);
  EXPECT_LT(at_truth, 0.02 * weight * cap * cap);
  EXPECT_GT(coverage_at(1.1), 5.0 * at_truth);
  EXPECT_GT(coverage_at(0.9), 5.0 * at_truth);
  EXPECT_LE(coverage_at(10.0), weight * cap * cap);
}

// Noisy views (2 mm, 1,000 points) of three of fit_accuracy_bench's tuning shapes (seeds=tune:
// box_3, cylinder_3, cylinder_5, sq/eval/accuracy_scenes.h) whose hidden side the data term alone
// gets wrong by 17-61 mm: with the camera known they come within a few millimetres.
TEST(FitCoverage, ViewpointRescuesNoisyViews) {
  const std::vector<AccuracyScene> scenes = AccuracyBenchScenes(kAccuracyTuneSeed);
  for (int k : {12, 13, 21}) {
    const Superquadric& truth = scenes[k].truth;
    const PointCloud cloud = AccuracyBenchView(scenes[k], 1000, 0.002).cloud;
    FitOptions o;
    o.denoise.neighbours = 0;    // the viewpoint alone: denoising rescues two of them too (fit_denoise_test.cpp)
    o.solve.clamp_factor = 0.0;  // and the cut-back start another (the next tests)
    o.coverage.estimate = false;  // no camera at all: the estimated one rescues them too (fit_generators_bench)
    auto plain = FitSuperquadric(cloud, o);
    o.coverage.viewpoint = scenes[k].camera;
    o.solve.clamp_factor = FitOptions().solve.clamp_factor;
    auto seen = FitSuperquadric(cloud, o);
    ASSERT_TRUE(plain.ok() && seen.ok());
    const double without = 1e3 * SuperquadricChamfer(plain->superquadric, truth, 4000, 20000).symmetric;
    const double with = 1e3 * SuperquadricChamfer(seen->superquadric, truth, 4000, 20000).symmetric;
    SCOPED_TRACE("shape " + std::to_string(k) + ": " + std::to_string(without) + " -> " + std::to_string(with) + " mm");
    EXPECT_GT(without, 15.0);
    EXPECT_LT(with, 6.0);
  }
}

// A ray-cast camera returns about cos(angle) x area points from a patch, so surface seen at a
// grazing angle is sparse. With coverage weighted by area alone these clean table-top views
// (sq-eval batch --objects random, scenes 2053 and 2181) were fitted with sizes 7.4 and 8.4 mm
// off; with the projected area they are exact (Chamfer at the sampling floor, centre within 1 mm).
TEST(FitCoverage, RayCastViewsAreFittedExactly) {
  for (std::uint64_t index : {2053u, 2181u}) {
    ShapeSpec shape;
    shape.superquadric = RandomSuperquadric(index + 1);
    SceneOptions so;
    so.noise_sigma_m = 0.0;
    so.seed = index + 1;
    auto scene = MakeScene(shape, so);
    ASSERT_TRUE(scene.ok()) << scene.status().message();
    FitOptions o;
    o.support.plane = scene->table;
    o.coverage.viewpoint = scene->camera.position();
    auto fit = FitSuperquadric(scene->cloud, o);
    ASSERT_TRUE(fit.ok()) << fit.status().message();
    const Superquadric& truth = scene->truth.superquadric();
    const double chamfer_mm = 1e3 * SuperquadricChamfer(fit->superquadric, truth, 4000, 20000).symmetric;
    SCOPED_TRACE("scene " + std::to_string(index) + ": Chamfer " + std::to_string(chamfer_mm) + " mm");
    EXPECT_LT(chamfer_mm, 1.2);  // the metric's sampling floor here is 0.5-0.9 mm; area-only weighting: 2.2 and 4.0
    EXPECT_LT((fit->superquadric.center - truth.center).norm(), 1e-3);
  }
}

// The cereal box (19 x 6 x 24 cm) seen nearly face-on, 2 mm noise, after sq-filter (scene seeds
// 44 and 56, the paper batch's cereal_box/43 and /55): the candidates, solved without the coverage
// term, grow the hidden 6 cm depth far behind the data, where the term's bounded loss cannot pull
// it back (85 and 47 mm Chamfer); the second start cut back to the data
// (FitOptions::solve.clamp_factor) recovers the box (6.6 and 6.8 mm).
TEST(FitCoverage, HiddenDepthGrownBehindTheDataIsCutBack) {
  for (std::uint64_t seed : {44u, 56u}) {
    auto shape = PaperObject("cereal_box");
    ASSERT_TRUE(shape.ok());
    SceneOptions so;
    so.noise_sigma_m = 0.002;
    so.table_radius_m = 0.15;
    so.seed = seed;
    auto scene = MakeScene(*shape, so);
    ASSERT_TRUE(scene.ok()) << scene.status().message();
    // sq-filter's chain as in sq-eval batch --table-radius 0.15, with the box's lowest centimetre
    // left in the table band (--cut-bottom): the view that lets the hidden depth grow (with its
    // bottom given back, the grown fit stays within 10 mm).
    FilterOptions fo;
    fo.voxel_size_m = 0.002;
    fo.plane_keep_bottom = false;
    fo.up = scene->table.normal;
    auto filtered = FilterScene(scene->cloud, fo);
    ASSERT_TRUE(filtered.ok() && filtered->plane.has_value()) << filtered.status().message();
    FitOptions o;
    o.denoise.neighbours = 0;  // denoising alone keeps these depths within 5 mm (fit_denoise_test.cpp)
    o.support.plane = filtered->plane;
    o.coverage.viewpoint = scene->camera.position();
    const Superquadric& truth = scene->truth.superquadric();
    auto cut = FitSuperquadric(filtered->object, o);
    o.solve.clamp_factor = 0.0;
    auto grown = FitSuperquadric(filtered->object, o);
    ASSERT_TRUE(cut.ok() && grown.ok());
    const double with_mm = 1e3 * SuperquadricChamfer(cut->superquadric, truth, 4000, 20000).symmetric;
    const double without_mm = 1e3 * SuperquadricChamfer(grown->superquadric, truth, 4000, 20000).symmetric;
    SCOPED_TRACE("seed " + std::to_string(seed) + ": " + std::to_string(without_mm) + " -> " + std::to_string(with_mm) +
                 " mm");
    EXPECT_GT(without_mm, 20.0);
    EXPECT_LT(with_mm, 12.0);
  }
}

// Without a camera the cut-back start is tried too: the noisy tune-seed view of cylinder_1
// (fit_accuracy_bench seeds=tune, 2 mm, viewpoint=0), whose hidden depth the data term lets grow
// to 25.7 mm of Chamfer, comes back to 7.7 mm.
TEST(FitCoverage, HiddenDepthIsCutBackWithoutACameraToo) {
  const std::vector<AccuracyScene> scenes = AccuracyBenchScenes(kAccuracyTuneSeed);
  const AccuracyScene& scene = scenes[5];
  ASSERT_EQ(scene.name, "cylinder_1");
  FitOptions o;
  o.coverage.estimate = false;  // no camera at all (the estimated one and its depth bound hold it too)
  auto cut = FitSuperquadric(AccuracyBenchView(scene, 1000, 0.002).cloud, o);
  o.solve.clamp_factor = 0.0;
  auto grown = FitSuperquadric(AccuracyBenchView(scene, 1000, 0.002).cloud, o);
  ASSERT_TRUE(cut.ok() && grown.ok());
  const double with_mm = 1e3 * SuperquadricChamfer(cut->superquadric, scene.truth, 4000, 20000).symmetric;
  const double without_mm = 1e3 * SuperquadricChamfer(grown->superquadric, scene.truth, 4000, 20000).symmetric;
  SCOPED_TRACE(std::to_string(without_mm) + " -> " + std::to_string(with_mm) + " mm");
  EXPECT_GT(without_mm, 20.0);
  EXPECT_LT(with_mm, 10.0);
  EXPECT_LT(cut->cost, grown->cost);  // the cheaper of the two starts wins
}

// The grid's nearest and k nearest points against brute force, for queries inside and far
// outside the points' box, with exact duplicates among the points (ties ordered by index) and
// the neighbour counts the fit uses (8: sparse points, 12 and 30: denoising).
TEST(FitCoverage, GridSearchIsExact) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Vector3d> points;
  for (int i = 0; i < 500; ++i) points.push_back(Vector3d(unit(rng), 0.3 * unit(rng), 0.05 * unit(rng)));
  for (int i = 0; i < 40; ++i) points.push_back(points[static_cast<std::size_t>(7 * i)]);
  const int n = static_cast<int>(points.size());
  internal::PointGrid grid;
  grid.Build(points);
  std::vector<std::pair<double, int>> got;
  for (int t = 0; t < 300; ++t) {
    const Vector3d q = t % 5 == 4 ? points[static_cast<std::size_t>(7 * t % 280)]
                                  : Vector3d(unit(rng), unit(rng), unit(rng)) * (t % 3 == 0 ? 5.0 : 1.0);
    std::vector<std::pair<double, int>> all;
    for (int i = 0; i < n; ++i) all.emplace_back((points[static_cast<std::size_t>(i)] - q).squaredNorm(), i);
    std::sort(all.begin(), all.end());
    EXPECT_EQ(grid.Nearest(q, -1), all[0].second);
    for (int count : {8, 12, 30}) {
      grid.KNearest(q, count, all[0].second, &got);  // skipping the nearest one
      ASSERT_EQ(got.size(), static_cast<std::size_t>(count));
      for (int k = 0; k < count; ++k) {
        EXPECT_EQ(got[static_cast<std::size_t>(k)].second, all[static_cast<std::size_t>(k) + 1].second);
        EXPECT_EQ(got[static_cast<std::size_t>(k)].first, all[static_cast<std::size_t>(k) + 1].first);
      }
    }
  }
  grid.KNearest(points[0], n + 5, -1, &got);  // more than there are: all of them
  EXPECT_EQ(got.size(), static_cast<std::size_t>(n));
}

TEST(FitCoverage, OptionsAreValidated) {
  FitOptions o;
  o.coverage.viewpoint = Vector3d(0.0, std::nan(""), 0.0);
  EXPECT_FALSE(ValidateFitOptions(o).ok());
  o.coverage.viewpoint = Vector3d::Zero();
  EXPECT_TRUE(ValidateFitOptions(o).ok());
  o.coverage.cap = 0.0;
  EXPECT_FALSE(ValidateFitOptions(o).ok());
  o.coverage.cap = 0.05;
  o.coverage.samples = 0;
  EXPECT_FALSE(ValidateFitOptions(o).ok());
}

TEST(PcdViewpoint, SensorOriginRoundTrips) {
  PointCloud c;
  c.points = {Vector3d(0.1, 0.2, 0.3), Vector3d(0.4, 0.5, 0.6)};
  c.sensor_origin = Vector3d(0.25, -1.5, 3.0e-3);
  const std::string dir = test::ScratchDir();
  for (const char* name : {"/a.pcd", "/b.ply"}) {
    ASSERT_TRUE(WriteCloud(c, dir + name).ok());
    auto back = ReadCloud(dir + name);
    ASSERT_TRUE(back.ok());
    if (std::string(name) == "/a.pcd") {
      ASSERT_TRUE(back->cloud.sensor_origin.has_value());
      EXPECT_EQ(*back->cloud.sensor_origin, *c.sensor_origin);
    } else {
      EXPECT_FALSE(back->cloud.sensor_origin.has_value());  // PLY has no viewpoint
    }
  }
  test::WriteText(dir + "/bad.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\n"
                                    "VIEWPOINT 0 0 nan 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2 3\n");
  auto bad = ReadCloud(dir + "/bad.pcd");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("VIEWPOINT"), std::string::npos) << bad.status().message();
}

std::string Quote(const std::string& s) { return "'" + s + "'"; }

TEST(SqFitViewpoint, ParsesTheOptionAndUsesThePcdViewpoint) {
  const std::string dir = test::ScratchDir();
  Superquadric truth;
  truth.size = Vector3d(0.05, 0.04, 0.03);
  truth.epsilon = Eigen::Vector2d(0.5, 0.5);
  PartialViewOptions view;
  view.camera_position = Vector3d(0.1, -0.2, -0.35);
  view.num_points = 500;
  PartialView pv = MakePartialView(truth, view);
  pv.cloud.sensor_origin = view.camera_position;
  ASSERT_TRUE(WriteCloud(pv.cloud, dir + "/view.pcd").ok());
  pv.cloud.sensor_origin.reset();
  ASSERT_TRUE(WriteCloud(pv.cloud, dir + "/view.txt").ok());
  const std::string fit = Quote(test::ToolPath("sq-fit"));
  // Numbers as every numeric option reads them (cli.h): nan and an underflow to 0 are rejected too.
  for (const char* bad : {"1,2", "1,2,3,4", "a,b,c", "1,,3", "1,2,inf", "nan,0,0", "1e-400,0,0"}) {
    const auto r = test::Run(fit + " " + Quote(dir + "/view.pcd") + " --viewpoint=" + Quote(bad) + " -o " +
                             Quote(dir + "/bad.json"));
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("--viewpoint"), std::string::npos) << r.err;
    EXPECT_FALSE(test::FileExists(dir + "/bad.json"));
  }
  // No VIEWPOINT in a text cloud: exit 3.
  const auto none = test::Run(fit + " " + Quote(dir + "/view.txt") + " --viewpoint pcd -o " + Quote(dir + "/n.json"));
  EXPECT_EQ(none.exit_code, 3) << none.err;
  EXPECT_NE(none.err.find("VIEWPOINT"), std::string::npos) << none.err;
  // The PCD's viewpoint and the same point given explicitly: the same model.
  const auto a = test::Run(fit + " " + Quote(dir + "/view.pcd") + " --viewpoint pcd -o " + Quote(dir + "/a.json"));
  const auto b = test::Run(fit + " " + Quote(dir + "/view.pcd") + " --viewpoint 0.1,-0.2,-0.35 -o " +
                           Quote(dir + "/b.json"));
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(b.exit_code, 0) << b.err;
  auto ja = nlohmann::json::parse(test::ReadText(dir + "/a.json"));
  auto jb = nlohmann::json::parse(test::ReadText(dir + "/b.json"));
  EXPECT_EQ(ja["superquadric"], jb["superquadric"]);
  std::vector<double> size;
  for (int k = 0; k < 3; ++k) size.push_back(ja["superquadric"]["size"][k].get<double>());
  std::sort(size.rbegin(), size.rend());
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(size[k], truth.size[k], 0.002);
  // The fit records its camera.
  ASSERT_TRUE(ja["fit"].contains("viewpoint")) << ja.dump();
  EXPECT_NEAR(ja["fit"]["viewpoint"][1].get<double>(), -0.2, 1e-12);

  // Default (auto): a PCD VIEWPOINT away from the origin is used ("pcd"); a text cloud gets an
  // estimated camera on the right side; --viewpoint none gives no camera.
  const auto c = test::Run(fit + " " + Quote(dir + "/view.pcd") + " -o " + Quote(dir + "/c.json"));
  ASSERT_EQ(c.exit_code, 0) << c.err;
  auto jc = nlohmann::json::parse(test::ReadText(dir + "/c.json"));
  EXPECT_EQ(jc["superquadric"], ja["superquadric"]);
  EXPECT_EQ(jc["fit"]["viewpoint"], ja["fit"]["viewpoint"]);
  EXPECT_EQ(jc["fit"]["viewpoint_source"], "pcd");
  EXPECT_EQ(jb["fit"]["viewpoint_source"], "given");
  const auto n = test::Run(fit + " " + Quote(dir + "/view.pcd") + " --viewpoint none -o " + Quote(dir + "/d.json"));
  ASSERT_EQ(n.exit_code, 0) << n.err;
  EXPECT_FALSE(nlohmann::json::parse(test::ReadText(dir + "/d.json"))["fit"].contains("viewpoint"));
  const auto t = test::Run(fit + " " + Quote(dir + "/view.txt") + " -o " + Quote(dir + "/t.json"));
  ASSERT_EQ(t.exit_code, 0) << t.err;
  auto jt = nlohmann::json::parse(test::ReadText(dir + "/t.json"));
  ASSERT_TRUE(jt["fit"].contains("viewpoint")) << jt.dump();
  EXPECT_EQ(jt["fit"]["viewpoint_source"], "estimated");
  Vector3d centroid = Vector3d::Zero();
  for (const Vector3d& p : pv.cloud.points) centroid += p;
  centroid /= static_cast<double>(pv.cloud.size());
  const Vector3d estimated(jt["fit"]["viewpoint"][0].get<double>(), jt["fit"]["viewpoint"][1].get<double>(),
                           jt["fit"]["viewpoint"][2].get<double>());
  EXPECT_GT((estimated - centroid).normalized().dot((view.camera_position - centroid).normalized()), std::cos(M_PI / 4));
  // A camera-frame cloud (camera at the origin) with a zero VIEWPOINT: the origin is on the
  // estimated side, so it is the camera ("pcd"), and the model is the given camera's, moved.
  PointCloud camera_frame = pv.cloud;
  for (Vector3d& p : camera_frame.points) p -= view.camera_position;
  camera_frame.sensor_origin = Vector3d::Zero();
  ASSERT_TRUE(WriteCloud(camera_frame, dir + "/zero.pcd").ok());
  const auto z = test::Run(fit + " " + Quote(dir + "/zero.pcd") + " -o " + Quote(dir + "/z.json"));
  ASSERT_EQ(z.exit_code, 0) << z.err;
  auto jz = nlohmann::json::parse(test::ReadText(dir + "/z.json"));
  EXPECT_EQ(jz["fit"]["viewpoint_source"], "pcd");
  EXPECT_NEAR(jz["fit"]["viewpoint"][2].get<double>(), 0.0, 1e-12);
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(jz["superquadric"]["center"][k].get<double>() + view.camera_position[k],
                ja["superquadric"]["center"][k].get<double>(), 1e-3);
}

}  // namespace
}  // namespace sq::fit_coverage_test
