// Speed and peak memory of FitSuperquadric (docs/results.md, "sq-fit speed and memory"), single thread, on partial views of
// a posed rounded box (6 x 4 x 3 cm semi-axes, 2 mm noise) with 200 / 1,000 / 5,000 / 50,000
// points, for the three solvers (lm, the default; ceres; ipopt), with or without restarts, and
// with the mixture outlier model
// (`FitOptions::robust`), and with the camera known (`FitOptions::coverage.viewpoint`, the visible-coverage
// term).
//
// Counters: peak_heap_kB is the high-water mark of live heap bytes allocated through operator new
// during one fit (counted by the replacement operators below; Ipopt's and Ceres' C++ allocations
// go through them, Fortran/C malloc inside MUMPS does not), rss_kB the process's peak resident set
// after the run (getrusage; run one benchmark per process with --benchmark_filter for a clean
// figure), final_iters the final solve's iterations and kev the fit's work in thousands of residual
// evaluations (FitResult::point_evaluations), which the machine's load does not change.
//
//     build/bench/fit_bench --benchmark_filter='Ipopt' --benchmark_min_time=1
#include <sys/resource.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include <benchmark/benchmark.h>

#include "sq/eval/synthetic_view.h"
#include "sq/fit/fit.h"

namespace {
std::atomic<std::size_t> g_live{0}, g_peak{0};
}

void* operator new(std::size_t n) {
  // A size header in front of each block so that delete can subtract it.
  void* p = std::malloc(n + 16);
  if (p == nullptr) throw std::bad_alloc();
  *static_cast<std::size_t*>(p) = n;
  const std::size_t live = g_live.fetch_add(n) + n;
  std::size_t peak = g_peak.load();
  while (live > peak && !g_peak.compare_exchange_weak(peak, live)) {
  }
  return static_cast<char*>(p) + 16;
}
void operator delete(void* p) noexcept {
  if (p == nullptr) return;
  char* base = static_cast<char*>(p) - 16;
  g_live.fetch_sub(*reinterpret_cast<std::size_t*>(base));
  std::free(base);
}
void operator delete(void* p, std::size_t) noexcept { operator delete(p); }
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete[](void* p) noexcept { operator delete(p); }
void operator delete[](void* p, std::size_t) noexcept { operator delete(p); }

namespace {

const sq::Vector3d kCamera(0.1, 0.1, -0.4);

sq::PointCloud MakeCloud(std::size_t points) {
  sq::Superquadric truth;
  truth.size = sq::Vector3d(0.06, 0.04, 0.03);
  truth.epsilon = Eigen::Vector2d(0.5, 0.5);
  truth.rotation = sq::RotationFromRpy(sq::Vector3d(0.3, -0.5, 0.9));
  truth.center = sq::Vector3d(0.02, -0.01, 0.0);
  sq::PartialViewOptions view;
  view.camera_position = kCamera;
  view.num_points = points;
  view.noise_sigma_m = 0.002;
  view.seed = 3;
  return sq::MakePartialView(truth, view).cloud;
}

void RunFit(benchmark::State& state, sq::FitSolver solver, bool restarts, bool robust = false,
            bool viewpoint = false) {
  const sq::PointCloud cloud = MakeCloud(static_cast<std::size_t>(state.range(0)));
  sq::FitOptions options;
  options.solve.solver = solver;
  options.candidates.restarts = restarts;
  options.robust.enabled = robust;
  if (viewpoint) options.coverage.viewpoint = kCamera;
  std::size_t peak_heap = 0;
  int iterations = 0;
  std::size_t evaluations = 0;
  for (auto _ : state) {
    const std::size_t before = g_live.load();
    g_peak.store(before);
    auto fit = sq::FitSuperquadric(cloud, options);
    if (!fit.ok()) {
      state.SkipWithError(fit.status().message().c_str());
      return;
    }
    peak_heap = std::max(peak_heap, g_peak.load() - before);
    iterations = fit->iterations;
    evaluations = fit->point_evaluations;
    benchmark::DoNotOptimize(fit->superquadric.size);
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  state.counters["peak_heap_kB"] = static_cast<double>(peak_heap) / 1024.0;
  state.counters["rss_kB"] = static_cast<double>(usage.ru_maxrss);
  state.counters["final_iters"] = iterations;
  state.counters["kev"] = 1e-3 * static_cast<double>(evaluations);
}

void BM_FitIpopt(benchmark::State& s) { RunFit(s, sq::FitSolver::kIpopt, true); }
void BM_FitLm(benchmark::State& s) { RunFit(s, sq::FitSolver::kLm, true); }
void BM_FitLmRobust(benchmark::State& s) { RunFit(s, sq::FitSolver::kLm, true, true); }
void BM_FitLmViewpoint(benchmark::State& s) { RunFit(s, sq::FitSolver::kLm, true, false, true); }
void BM_FitCeres(benchmark::State& s) { RunFit(s, sq::FitSolver::kCeres, true); }
void BM_FitCeresRobust(benchmark::State& s) { RunFit(s, sq::FitSolver::kCeres, true, true); }
void BM_FitCeresViewpoint(benchmark::State& s) { RunFit(s, sq::FitSolver::kCeres, true, false, true); }
void BM_FitIpoptNoRestarts(benchmark::State& s) { RunFit(s, sq::FitSolver::kIpopt, false); }
void BM_FitCeresNoRestarts(benchmark::State& s) { RunFit(s, sq::FitSolver::kCeres, false); }

}  // namespace

BENCHMARK(BM_FitIpopt)->Arg(200)->Arg(1000)->Arg(5000)->Arg(50000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FitLm)->Arg(200)->Arg(1000)->Arg(5000)->Arg(50000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FitLmRobust)->Arg(200)->Arg(1000)->Arg(5000)->Arg(50000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FitLmViewpoint)->Arg(200)->Arg(1000)->Arg(5000)->Arg(50000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FitCeres)->Arg(200)->Arg(1000)->Arg(5000)->Arg(50000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FitCeresRobust)->Arg(200)->Arg(1000)->Arg(5000)->Arg(50000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FitCeresViewpoint)->Arg(200)->Arg(1000)->Arg(5000)->Arg(50000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FitIpoptNoRestarts)->Arg(1000)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FitCeresNoRestarts)->Arg(1000)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
