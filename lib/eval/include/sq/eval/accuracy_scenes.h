// The scene set of sq-fit's accuracy table (bench/fit_accuracy_bench.cpp, docs/sq-fit.md) and of
// the tests that check its figures: 24 posed superquadrics with known truth, each with the camera
// that sees it, and the single partial view of each (MakePartialView) that the benchmark fits.
//
// Shapes: six sizes x four exponent pairs = 24, in this order (scene k = 4 size + shape):
//   semi-axes [mm]  (30, 30, 30) (35, 25, 60) (50, 40, 30) (60, 30, 90) (80, 50, 40) (120, 60, 80)
//   exponents       box (0.1, 0.1), cylinder (0.1, 1.0), ellipsoid (1.0, 1.0), rounded box (0.5, 0.5)
// named "<shape>_<size index>" ("box_0" ... "rounded_5").
//
// Seeds: the benchmark's `seeds=tune` is seed 1 (kAccuracyTuneSeed), `seeds=report` seed 1000
// (kAccuracyReportSeed); tuning and reporting never share a scene or a view. Scene k's view is
// drawn with seed 100 seed + k.
//
// The random draws must not change: the accuracy figures (docs/results.md) and several tests'
// thresholds were measured on exactly these scenes. Every draw is sequenced explicitly (never two draws in one
// expression, whose order C++ leaves unspecified and GCC and clang evaluate oppositely), so the
// scenes are the same with every compiler; the Gaussian and uniform draws are the standard
// library's distributions, so they are bit-identical only with libstdc++ (Debian's).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sq/core/superquadric.h"
#include "sq/eval/synthetic_view.h"

namespace sq {

inline constexpr std::uint64_t kAccuracyTuneSeed = 1;
inline constexpr std::uint64_t kAccuracyReportSeed = 1000;

struct AccuracyScene {
  Superquadric truth;   // world frame
  Vector3d camera;      // camera centre, world frame [m]; it looks at truth.center
  std::string name;     // "<box|cylinder|ellipsoid|rounded>_<size index 0-5>"
  std::uint64_t view_seed = 0;  // PartialViewOptions::seed of this scene's view: 100 seed + k
};

// The 24 shapes in uniformly random orientations (a normalised 4-D Gaussian quaternion), centres
// uniform in the 0.2 m cube around the world origin, each seen from a uniformly random direction
// 0.3-0.5 m (uniform) from its centre.
std::vector<AccuracyScene> AccuracyBenchScenes(std::uint64_t seed);

// `scenes=table`: the same 24 shapes standing upright on the table z = 0 (object z axis = world z,
// uniform random yaw, the lowest point on the table), centres uniform in the 0.2 m square around
// the origin, seen from a uniform random azimuth looking down 60 degrees from 0.3-0.5 m (the iCub's
// view of a table top). Draws its own poses from seed + 7; sizes, names and view seeds are those of
// AccuracyBenchScenes(seed).
std::vector<AccuracyScene> AccuracyBenchTableScenes(std::uint64_t seed);

// The benchmark's view of `scene`: `num_points` points (outliers included, >= 1) of the surface
// facing scene.camera with isotropic Gaussian noise `noise_sigma_m` [m, >= 0] and a share
// `outlier_fraction` [0, 1) of uniform outliers (MakePartialView's default margin), drawn with
// scene.view_seed. The benchmark's conditions: clean (0, 0), noise (0.002, 0), outliers (0, 0.1),
// both (0.002, 0.1), outNN (0, NN / 100).
PartialView AccuracyBenchView(const AccuracyScene& scene, std::size_t num_points, double noise_sigma_m,
                              double outlier_fraction = 0.0);

}  // namespace sq
