#include "sq/eval/accuracy_scenes.h"

#include <cmath>
#include <random>

#include <Eigen/Geometry>

namespace sq {

// The draws below are in the order GCC evaluated the expressions they replace (function arguments
// right to left): a vector's z first, a quaternion's z, y, x, then w. Reordering them changes every
// scene after the first draw.

std::vector<AccuracyScene> AccuracyBenchScenes(std::uint64_t seed) {
  const double sizes[6][3] = {{0.030, 0.030, 0.030}, {0.035, 0.025, 0.060}, {0.050, 0.040, 0.030},
                              {0.060, 0.030, 0.090}, {0.080, 0.050, 0.040}, {0.120, 0.060, 0.080}};
  const double eps[4][2] = {{0.1, 0.1}, {0.1, 1.0}, {1.0, 1.0}, {0.5, 0.5}};
  const char* eps_name[4] = {"box", "cylinder", "ellipsoid", "rounded"};
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<AccuracyScene> scenes;
  for (int s = 0; s < 6; ++s) {
    for (int e = 0; e < 4; ++e) {
      AccuracyScene sc;
      sc.truth.size = Vector3d(sizes[s][0], sizes[s][1], sizes[s][2]);
      sc.truth.epsilon = Eigen::Vector2d(eps[e][0], eps[e][1]);
      // A normalised 4-D Gaussian is a uniformly random unit quaternion.
      const double qz = gauss(rng), qy = gauss(rng), qx = gauss(rng), qw = gauss(rng);
      sc.truth.rotation = Eigen::Quaterniond(qw, qx, qy, qz).normalized().toRotationMatrix();
      const double cz = unit(rng), cy = unit(rng), cx = unit(rng);
      sc.truth.center = Vector3d(cx - 0.5, cy - 0.5, cz - 0.5) * 0.2;
      const double dz = gauss(rng), dy = gauss(rng), dx = gauss(rng);
      const double distance_m = 0.3 + 0.2 * unit(rng);
      sc.camera = sc.truth.center + Vector3d(dx, dy, dz).normalized() * distance_m;
      sc.name = std::string(eps_name[e]) + "_" + std::to_string(s);
      sc.view_seed = seed * 100 + scenes.size();
      scenes.push_back(sc);
    }
  }
  return scenes;
}

std::vector<AccuracyScene> AccuracyBenchTableScenes(std::uint64_t seed) {
  std::vector<AccuracyScene> scenes = AccuracyBenchScenes(seed);
  std::mt19937_64 rng(seed + 7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double down = 60.0 * M_PI / 180.0;
  for (AccuracyScene& sc : scenes) {
    const double yaw = 2.0 * M_PI * unit(rng), azimuth = 2.0 * M_PI * unit(rng);
    sc.truth.rotation = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
    const double cy = unit(rng), cx = unit(rng);
    sc.truth.center = Vector3d(cx - 0.5, cy - 0.5, 0.0) * 0.2;
    sc.truth.center.z() = sc.truth.size.z();
    const Vector3d dir(std::cos(down) * std::cos(azimuth), std::cos(down) * std::sin(azimuth), std::sin(down));
    sc.camera = sc.truth.center + dir * (0.3 + 0.2 * unit(rng));
  }
  return scenes;
}

PartialView AccuracyBenchView(const AccuracyScene& scene, std::size_t num_points, double noise_sigma_m,
                              double outlier_fraction) {
  PartialViewOptions view;
  view.camera_position = scene.camera;
  view.num_points = num_points;
  view.noise_sigma_m = noise_sigma_m;
  view.outlier_fraction = outlier_fraction;
  view.seed = scene.view_seed;
  return MakePartialView(scene.truth, view);
}

}  // namespace sq
