// CPU per simulated grasp of the physics judge (lib/sim, sq-eval simulate): one grasp-and-lift
// trial in MuJoCo from building the model to the verdict (printed, never asserted). Goal: <= 2 s
// of CPU per trial.
//
//   build/bench/sim_bench
//
// Cases: a 5 x 7 x 12 cm box grasped by the planner's right-hand grasp (a lift), the same grasp
// 15 cm up (closing on nothing), and a cylinder given as a mesh cut into 4 convex slabs.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <string>

#include "sq/grasp/grasp.h"
#include "sq/grasp/robot.h"
#include "sq/sim/grasp_trial.h"

namespace {

using namespace sq;

std::string RobotPath(const char* file) { return std::string(SQ_SOURCE_DIR) + "/robot/" + file; }

Superquadric Upright(const Vector3d& size, const Eigen::Vector2d& epsilon) {
  Superquadric s;
  s.size = size;
  s.epsilon = epsilon;
  s.center = Vector3d(-0.3, 0.0, -0.19 + size.z());
  return s;
}

struct Case {
  SimScene scene;
  HandModel hand;
  GraspCandidate grasp;
};

Case MakeCase(const Superquadric& object, bool as_mesh) {
  Case c;
  c.scene.table.normal = Vector3d::UnitZ();
  c.scene.table.offset = 0.19;
  c.scene.object = as_mesh ? SimObjectFromMeshSlabs(MeshSuperquadric(object, 16), Vector3d::UnitZ(), 4, "mesh")
                           : SimObjectFromSuperquadric(object, "box");
  auto robot = ReadRobotFile(RobotPath("icub.yaml"));
  auto hand = ReadHandModel(RobotPath("icub.yaml"), "right");
  if (!robot.ok() || !hand.ok()) {
    std::fprintf(stderr, "sim_bench: cannot read robot/icub.yaml\n");
    std::exit(1);
  }
  c.hand = *hand;
  const GraspResult g = ComputeGrasps(object, c.scene.table, *robot, {"right"}, GraspOptions{});
  if (g.grasps.empty()) {
    std::fprintf(stderr, "sim_bench: no grasp\n");
    std::exit(1);
  }
  c.grasp = g.grasps.front();
  return c;
}

void Trial(benchmark::State& state, const Case& c, const Vector3d& offset) {
  GraspTrialResult last;
  const Eigen::Translation3d move(offset);
  for (auto _ : state) {
    auto r = RunGraspTrial(c.scene, c.hand, move * c.grasp.root_from_pregrasp, move * c.grasp.root_from_hand);
    if (!r.ok()) {
      state.SkipWithError(r.status().message().c_str());
      return;
    }
    last = *r;
    benchmark::DoNotOptimize(last);
  }
  state.counters["success"] = last.success;
  state.counters["lift_mm"] = 1000.0 * last.lift_m;
  state.counters["slip_mm"] = 1000.0 * last.slip_m;
  state.counters["steps"] = last.steps;
}

void BM_SimBoxLift(benchmark::State& state) {
  static const Case c = MakeCase(Upright(Vector3d(0.025, 0.035, 0.06), Eigen::Vector2d(0.1, 0.1)), false);
  Trial(state, c, Vector3d::Zero());
}
void BM_SimBoxGrasp15cmUp(benchmark::State& state) {
  static const Case c = MakeCase(Upright(Vector3d(0.025, 0.035, 0.06), Eigen::Vector2d(0.1, 0.1)), false);
  Trial(state, c, Vector3d(0, 0, 0.15));
}
void BM_SimCylinderMeshSlabs(benchmark::State& state) {
  static const Case c = MakeCase(Upright(Vector3d(0.03, 0.03, 0.08), Eigen::Vector2d(0.2, 1.0)), true);
  Trial(state, c, Vector3d::Zero());
}

BENCHMARK(BM_SimBoxLift)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_SimBoxGrasp15cmUp)->Unit(benchmark::kMillisecond)->Iterations(5);
BENCHMARK(BM_SimCylinderMeshSlabs)->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace

BENCHMARK_MAIN();
