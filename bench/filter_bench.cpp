// Speed and peak memory of sq-filter's default chain (sq::FilterScene with default FilterOptions)
// on a synthetic organized 600 x 500 = 300,000-point scene, and on the real PCL mug scene when
// ../shared/data is present. Printed, never asserted. Run: build/bench/filter_bench
//
// The synthetic scene is ray-cast from a camera at the origin (optical frame: z forward, y down)
// with fx = fy = 525: a table tilted 33 degrees towards the camera with three ellipsoids standing
// on it, a wall 2.5 m away behind it, 1.5 mm depth noise and 1% flying pixels (random depth
// along the ray). Every pixel has a depth, so all 300,000 points are finite.
#include <sys/resource.h>

#include <cmath>
#include <random>

#include <Eigen/Geometry>
#include <benchmark/benchmark.h>

#include "sq/filter/filter.h"
#include "sq/io/cloud_io.h"

namespace {

using Eigen::Vector3d;

// Behind the table, a wall (as in the PCL mug scene) fills the rest of the image.
constexpr double kWallDepthM = 2.5;

struct Ellipsoid {
  Vector3d center, radii;
};

// `up`: the table normal (towards the camera); the table's centre is 0.9 m in front of the camera
// along the optical axis, pushed `drop_m` down (optical y).
sq::PointCloud MakeOrganizedScene(std::uint32_t width, std::uint32_t height, const Vector3d& up_direction,
                                  double drop_m) {
  const double f = 525.0, cx = width / 2.0, cy = height / 2.0;
  const Vector3d up = up_direction.normalized();
  const Vector3d table_point(0.0, drop_m, 0.9);
  const Vector3d table_x = Vector3d::UnitX(), table_y = up.cross(table_x);
  const double table_half = 0.6;
  std::vector<Ellipsoid> objects;
  for (const auto& [u, v, r, h] : {std::array<double, 4>{-0.15, 0.05, 0.04, 0.07},
                                   {0.05, -0.1, 0.035, 0.1}, {0.2, 0.1, 0.05, 0.05}})
    objects.push_back({table_point + u * table_x + v * table_y + h * up, Vector3d(r, r, h)});
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.0015);
  std::uniform_real_distribution<double> unit(0.0, 1.0);

  sq::PointCloud cloud;
  cloud.width = width;
  cloud.height = height;
  cloud.points.resize(std::size_t(width) * height);
  cloud.rgb.resize(cloud.points.size());
  for (std::uint32_t v = 0; v < height; ++v)
    for (std::uint32_t u = 0; u < width; ++u) {
      const Vector3d ray = Vector3d((u - cx) / f, (v - cy) / f, 1.0).normalized();
      double best = HUGE_VAL;
      std::uint32_t colour = 0x808080;
      // Ellipsoids with axis `up`: solve |A (t ray - c)| = 1 with A the scaling in the table frame.
      for (const auto& e : objects) {
        Eigen::Matrix3d frame;
        frame << table_x, table_y, up;
        const Vector3d a = (frame.transpose() * ray).cwiseQuotient(e.radii);
        const Vector3d b = (frame.transpose() * (-e.center)).cwiseQuotient(e.radii);
        const double qa = a.squaredNorm(), qb = 2 * a.dot(b), qc = b.squaredNorm() - 1.0;
        const double disc = qb * qb - 4 * qa * qc;
        if (disc < 0) continue;
        const double t = (-qb - std::sqrt(disc)) / (2 * qa);
        if (t > 0 && t < best) best = t, colour = 0xc02020;
      }
      {  // the table
        const double denom = up.dot(ray);
        const double t = std::abs(denom) < 1e-9 ? -1.0 : up.dot(table_point) / denom;
        const Vector3d p = t * ray - table_point;
        if (t > 0 && t < best && std::abs(p.dot(table_x)) <= table_half && std::abs(p.dot(table_y)) <= table_half)
          best = t, colour = 0x8b5a2b;
      }
      if (!std::isfinite(best)) best = kWallDepthM / ray.z(), colour = 0x404040;  // the back wall
      const std::size_t i = std::size_t(v) * width + u;
      if (!std::isfinite(best)) {
        cloud.points[i] = Vector3d::Constant(std::nan(""));
        continue;
      }
      const double t = unit(rng) < 0.01 ? best * (0.3 + 0.7 * unit(rng)) : best + noise(rng);
      cloud.points[i] = t * ray;
      cloud.rgb[i] = colour;
    }
  cloud.frame = "camera_optical";
  return cloud;
}

double PeakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // ru_maxrss is in KiB on Linux
}

void Report(benchmark::State& state, const sq::FilterResult& r, std::size_t points_in) {
  state.counters["points_in"] = static_cast<double>(points_in);
  state.counters["object_points"] = static_cast<double>(r.object.size());
  state.counters["clusters"] = static_cast<double>(r.clusters.size());
  for (const auto& s : r.steps) {
    state.counters[s.name + "_ms"] = s.time_ms;
    state.counters[s.name + "_out"] = static_cast<double>(s.points_out);
  }
  state.counters["peak_rss_MB"] = PeakRssMb();
}

void RunChain(benchmark::State& state, const sq::PointCloud& scene, const sq::FilterOptions& options) {
  sq::FilterResult last;
  for (auto _ : state) {
    auto r = sq::FilterScene(scene, options);
    if (!r.ok()) {
      state.SkipWithError(r.status().message().c_str());
      return;
    }
    last = std::move(*r);
  }
  Report(state, last, scene.size());
}

void RunDefaultChain(benchmark::State& state, const sq::PointCloud& scene) { RunChain(state, scene, {}); }

// A robot looking down at a table 70 degrees below its optical axis: the table fills most of the
// image, the wall shows along the top (the usual grasping view).
void BM_DefaultChainOrganized300k(benchmark::State& state) {
  RunDefaultChain(state, MakeOrganizedScene(600, 500, Vector3d(0.0, -0.34, -0.94), 0.1));
}
BENCHMARK(BM_DefaultChainOrganized300k)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The harder case: a table seen at 33 degrees (the PCL mug scene's tilt) with the wall filling
// the upper half of the image. The wall's points are ~5 mm apart at 2.5 m, so downsampling barely
// thins them, and they go through every step.
void BM_DefaultChainOrganized300kWall(benchmark::State& state) {
  RunDefaultChain(state, MakeOrganizedScene(600, 500, Vector3d(0.0, -0.84, -0.55), 0.25));
}
BENCHMARK(BM_DefaultChainOrganized300kWall)->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The same with the wall cropped away (--crop -10,-10,0,10,10,1.5, as the PCL tutorial does).
void BM_CroppedChainOrganized300kWall(benchmark::State& state) {
  sq::FilterOptions options;
  options.crop_min = Vector3d(-10, -10, 0);
  options.crop_max = Vector3d(10, 10, 1.5);
  RunChain(state, MakeOrganizedScene(600, 500, Vector3d(0.0, -0.84, -0.55), 0.25), options);
}
BENCHMARK(BM_CroppedChainOrganized300kWall)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_DefaultChainMugScene(benchmark::State& state) {
  const std::string path = std::string(SQ_SHARED_DATA_DIR) + "/pcl/table_scene_mug_stereo_textured.pcd";
  sq::CloudReadOptions read_options;
  read_options.keep_non_finite = true;  // 640 x 480 organized, NaN pixels included
  auto scene = sq::ReadCloud(path, read_options);
  if (!scene.ok()) {
    state.SkipWithError(("../shared/data absent: " + scene.status().message()).c_str());
    return;
  }
  const sq::FilterOptions options;
  sq::FilterResult last;
  for (auto _ : state) {
    auto r = sq::FilterScene(scene->cloud, options);
    if (!r.ok()) {
      state.SkipWithError(r.status().message().c_str());
      return;
    }
    last = std::move(*r);
  }
  Report(state, last, scene->cloud.size());
}
BENCHMARK(BM_DefaultChainMugScene)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
