// Speed of the evaluation steps: scene generation (ray casting), fit and grasp scoring. Printed,
// never asserted. Run: build/bench/eval_bench
#include <benchmark/benchmark.h>

#include "sq/eval/scene.h"
#include "sq/eval/score.h"

namespace {

using namespace sq;

// The bottle of the paper object catalogue (scene.h PaperObjects).
ShapeSpec Bottle() { return *PaperObject("bottle"); }

void BM_SceneSuperquadric(benchmark::State& state) {
  const ShapeSpec bottle = Bottle();
  SceneOptions o;
  for (auto _ : state) {
    o.seed++;
    auto scene = MakeScene(bottle, o);
    benchmark::DoNotOptimize(scene);
  }
}
BENCHMARK(BM_SceneSuperquadric)->Unit(benchmark::kMillisecond);

void BM_ScoreFit(benchmark::State& state) {
  const auto scene = MakeScene(Bottle(), {});
  Superquadric fit = scene->truth.superquadric();
  fit.size *= 1.05;
  FitScoreOptions o;
  o.chamfer_reference_samples = static_cast<std::size_t>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(ScoreFit(scene->truth, fit, o));
}
BENCHMARK(BM_ScoreFit)->Arg(20000)->Arg(100000)->Unit(benchmark::kMillisecond);

void BM_ScoreHand(benchmark::State& state) {
  const auto scene = MakeScene(Bottle(), {});
  HandPose h;
  h.position = scene->truth.Centroid() + Vector3d(0, 0.06, 0);
  h.ellipsoid.size = Vector3d(0.03, 0.06, 0.03);
  h.ellipsoid.center = scene->truth.Centroid() + Vector3d(0, 0.03, 0);
  h.reachable = true;
  for (auto _ : state) benchmark::DoNotOptimize(ScoreHand(scene->truth, scene->table, h, {}));
}
BENCHMARK(BM_ScoreHand)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
