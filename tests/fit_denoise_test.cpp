// The denoising step of the fit (lib/fit/src/fit_denoise.cpp, FitOptions::denoise).
#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "../lib/fit/src/fit_problem.h"
#include "sq/core/superquadric.h"
#include "sq/eval/accuracy_scenes.h"
#include "sq/eval/synthetic_view.h"
#include "sq/fit/fit.h"
#include "sq/metrics/metrics.h"

namespace sq::fit_denoise_test {
namespace {

// RMS radial distance of the points to the true surface [m].
double RmsToSurface(const std::vector<Vector3d>& points, const Superquadric& truth) {
  double sum = 0.0;
  for (const Vector3d& p : points) {
    const double d = RadialDistance(truth.size, truth.epsilon, truth.ObjectFromWorld(p));
    sum += d * d;
  }
  return std::sqrt(sum / static_cast<double>(points.size()));
}

Superquadric Ellipsoid() {
  Superquadric s;
  s.size = Vector3d(0.05, 0.04, 0.03);
  s.epsilon = Eigen::Vector2d(1.0, 1.0);
  s.center = Vector3d(0.1, -0.05, 0.02);
  return s;
}

std::vector<Vector3d> View(const Superquadric& truth, double noise, std::uint64_t seed) {
  PartialViewOptions v;
  v.camera_position = truth.center + Vector3d(0.1, -0.2, 0.3);
  v.num_points = 1000;
  v.noise_sigma_m = noise;
  v.seed = seed;
  return MakePartialView(truth, v).cloud.points;
}

// 2 mm noise on a curved surface: the points come out at least twice as close to the true surface,
// the measured sigma is within 35 % of the true one, and millimetres give the same points scaled.
TEST(FitDenoise, MovesNoisyPointsOntoTheSurfaceAndMeasuresTheNoise) {
  const Superquadric truth = Ellipsoid();
  const std::vector<Vector3d> noisy = View(truth, 0.002, 3);
  const internal::DenoisedPoints d = internal::DenoisePoints(noisy, 30, 0.3);
  ASSERT_TRUE(d.applied);
  const double before = RmsToSurface(noisy, truth), after = RmsToSurface(d.points, truth);
  SCOPED_TRACE("rms " + std::to_string(1e3 * before) + " -> " + std::to_string(1e3 * after) + " mm");
  EXPECT_LT(after, 0.5 * before);
  EXPECT_NEAR(d.noise_sigma, 0.002, 0.0007);

  std::vector<Vector3d> mm = noisy;
  for (Vector3d& p : mm) p *= 1000.0;
  const internal::DenoisedPoints dm = internal::DenoisePoints(mm, 30, 0.3);
  ASSERT_TRUE(dm.applied);
  double worst = 0.0;
  for (std::size_t i = 0; i < mm.size(); ++i) worst = std::max(worst, (dm.points[i] / 1000.0 - d.points[i]).norm());
  EXPECT_LT(worst, 1e-9);
}

// Clean views, and a clean box with few points whose neighbourhoods straddle its edges, are left
// as given: the gate measures model error as no noise.
TEST(FitDenoise, LeavesCleanPointsAlone) {
  const internal::DenoisedPoints clean = internal::DenoisePoints(View(Ellipsoid(), 0.0, 4), 30, 0.3);
  EXPECT_FALSE(clean.applied);
  EXPECT_LT(clean.noise_sigma, 0.02 * clean.spacing);
  Superquadric box;
  box.size = Vector3d(0.08, 0.03, 0.015);
  box.epsilon = Eigen::Vector2d(0.1, 0.1);
  const internal::DenoisedPoints sparse_box = internal::DenoisePoints(SampleSurfaceUniform(box, 400, 9), 30, 0.3);
  EXPECT_FALSE(sparse_box.applied) << sparse_box.noise_sigma / sparse_box.spacing;
}

// The fit with and without it on noisy views of the three tune-seed shapes that the viewpoint test
// also uses (fit_coverage_test.cpp, no camera here): denoising takes at least two of them from over
// 15 mm to under 5 mm (cylinder_3 3.8, cylinder_5 1.5 mm; box_3 stays at 22.9), and reports what
// it did.
TEST(FitDenoise, RescuesNoisyViewsWithoutACamera) {
  int rescued = 0;
  const std::vector<AccuracyScene> scenes = AccuracyBenchScenes(kAccuracyTuneSeed);
  for (int k : {12, 13, 21}) {
    const Superquadric& truth = scenes[k].truth;
    const PointCloud cloud = AccuracyBenchView(scenes[k], 1000, 0.002).cloud;
    FitOptions o;
    o.solve.clamp_factor = 0.0;  // the denoising alone: the cut-back start rescues another (fit_coverage_test.cpp)
    o.coverage.estimate = false;  // and no camera: the estimated one rescues them too (fit_generators_bench)
    o.candidates.pinched_start = 0.0;  // with the pinched starts one of the two stays over 5 mm
    auto denoised = FitSuperquadric(cloud, o);
    o.denoise.neighbours = 0;
    auto raw = FitSuperquadric(cloud, o);
    ASSERT_TRUE(denoised.ok() && raw.ok());
    EXPECT_TRUE(denoised->denoised);
    EXPECT_NEAR(denoised->noise_sigma, 0.002, 0.0007);
    EXPECT_FALSE(raw->denoised);
    const double with = 1e3 * SuperquadricChamfer(denoised->superquadric, truth, 4000, 20000).symmetric;
    const double without = 1e3 * SuperquadricChamfer(raw->superquadric, truth, 4000, 20000).symmetric;
    SCOPED_TRACE("shape " + std::to_string(k) + ": " + std::to_string(without) + " -> " + std::to_string(with) + " mm");
    EXPECT_GT(without, 15.0);
    if (with < 5.0) ++rescued;
    // The reported distances are to the points as given: about the noise, not the smoothed rest.
    EXPECT_GT(denoised->rms_distance, 0.0015);
  }
  EXPECT_GE(rescued, 2);
}

}  // namespace
}  // namespace sq::fit_denoise_test
