// stereo-cloud speed and memory: the synthetic 640x480 pair (rendered once) to an organized cloud,
// and its parts (matching alone, cloud from disparity alone). Peak memory is the process's maximum
// resident set size after the runs (getrusage), reported as the counter peak_rss_MB.
//   build/bench/stereo_bench [--benchmark_filter=...]
#include <sys/resource.h>

#include <benchmark/benchmark.h>

#include "sq/stereo/stereo_cloud.h"
#include "sq/stereo/stereo_synthetic.h"

namespace {

const sq::SyntheticStereoPair& Pair(double yaw_rad) {
  static const sq::SyntheticStereoPair rectified = sq::RenderSyntheticStereoPair({});
  static const sq::SyntheticStereoPair unrectified = [] {
    sq::SyntheticStereoOptions o;
    o.right_yaw_rad = 0.02;
    return sq::RenderSyntheticStereoPair(o);
  }();
  return yaw_rad == 0 ? rectified : unrectified;
}

// CPU time [ms] of all the process's threads (SGBM and the filters run in parallel).
double ProcessCpuMs() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return (usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) * 1e3 + (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) * 1e-3;
}

double PeakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;
}

// The synthetic scene spans 0.45-1.2 m; --min-depth 0.4 gives 112 disparities (105 rounded up).
sq::StereoCloudOptions Options(int num_disparities) {
  sq::StereoCloudOptions o;
  o.min_depth_m = 0.4;
  o.match.num_disparities = num_disparities;
  return o;
}

void BM_PairToCloud(benchmark::State& state) {
  const sq::SyntheticStereoPair& pair = Pair(state.range(1) ? 0.02 : 0.0);
  const sq::StereoCloudOptions o = Options(int(state.range(0)));
  std::size_t points = 0;
  const double cpu0 = ProcessCpuMs();
  for (auto _ : state) {
    auto r = sq::ComputeStereoCloud(pair.calibration, pair.left, pair.right, sq::Image(), o);
    if (!r.ok()) state.SkipWithError(r.status().message().c_str());
    points = r->finite_points;
    benchmark::DoNotOptimize(r);
  }
  state.counters["cpu_ms_all_threads"] = (ProcessCpuMs() - cpu0) / double(state.iterations());
  state.counters["finite_points"] = double(points);
  state.counters["peak_rss_MB"] = PeakRssMb();
}
// Args: num_disparities (0 = from --min-depth: 112), unrectified (1 = rectify first).
BENCHMARK(BM_PairToCloud)->Args({0, 0})->Args({0, 1})->Args({64, 0})->Unit(benchmark::kMillisecond)->UseRealTime();

// A stream of unrectified pairs from one rig: the rectification maps made once.
void BM_PairToCloudReusedRectifier(benchmark::State& state) {
  const sq::SyntheticStereoPair& pair = Pair(0.02);
  const sq::StereoCloudOptions o = Options(0);
  auto rectifier = sq::StereoRectifier::Create(pair.calibration, pair.left.width, pair.left.height);
  const double cpu0 = ProcessCpuMs();
  for (auto _ : state)
    benchmark::DoNotOptimize(sq::ComputeStereoCloud(*rectifier, pair.calibration, pair.left, pair.right, sq::Image(), o));
  state.counters["cpu_ms_all_threads"] = (ProcessCpuMs() - cpu0) / double(state.iterations());
  state.counters["peak_rss_MB"] = PeakRssMb();
}
BENCHMARK(BM_PairToCloudReusedRectifier)->Unit(benchmark::kMillisecond)->UseRealTime();

// The reference: plain SGBM (3-way, block 5, P1 600, P2 2400, uniqueness 10, speckle
// 100/2) without padding, filling or smoothing.
void BM_PlainSgbm(benchmark::State& state) {
  const sq::SyntheticStereoPair& pair = Pair(0.0);
  sq::StereoMatchOptions o;
  o.num_disparities = int(state.range(0));
  o.p1 = 600;
  o.p2 = 2400;
  o.pad_left = false;
  o.fill_holes = false;
  o.smooth_radius_px = 0;
  const double cpu0 = ProcessCpuMs();
  for (auto _ : state) benchmark::DoNotOptimize(sq::MatchStereo(pair.left, pair.right, o));
  state.counters["cpu_ms_all_threads"] = (ProcessCpuMs() - cpu0) / double(state.iterations());
}
BENCHMARK(BM_PlainSgbm)->Arg(112)->Arg(64)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MatchOnly(benchmark::State& state) {
  const sq::SyntheticStereoPair& pair = Pair(0.0);
  sq::StereoMatchOptions o;
  o.num_disparities = int(state.range(0));
  o.smooth_radius_px = int(state.range(1));
  const double cpu0 = ProcessCpuMs();
  for (auto _ : state) benchmark::DoNotOptimize(sq::MatchStereo(pair.left, pair.right, o));
  state.counters["cpu_ms_all_threads"] = (ProcessCpuMs() - cpu0) / double(state.iterations());
  state.counters["peak_rss_MB"] = PeakRssMb();
}
// Args: num_disparities, smoothing radius (0 = off).
BENCHMARK(BM_MatchOnly)->Args({112, 4})->Args({112, 0})->Args({64, 4})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CloudFromDisparity(benchmark::State& state) {
  const sq::SyntheticStereoPair& pair = Pair(0.0);
  auto match = sq::MatchStereo(pair.left, pair.right, sq::StereoMatchOptions{}, 112);
  auto rectifier = sq::StereoRectifier::Create(pair.calibration, pair.left.width, pair.left.height);
  const sq::StereoCloudOptions o;
  for (auto _ : state)
    benchmark::DoNotOptimize(sq::CloudFromDisparity(match->disparity, rectifier->geometry(), pair.left, sq::Image(), o,
                                                    sq::Isometry3d::Identity(), "left"));
}
BENCHMARK(BM_CloudFromDisparity)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
