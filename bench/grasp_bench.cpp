// sq-grasp's speed and its geometric success rate on generated table scenes (printed, never
// asserted). Every rate is a geometric proxy judged against the TRUE shape (grasp_eval.h), not a
// robot success rate.
//
//   build/bench/grasp_bench                 # the sweep tables, then the timing benchmark
//   build/bench/grasp_bench --no-tables     # the timing benchmark only
//   build/bench/grasp_bench --fit-rows-only # only the rows fitting partial views with sq-fit
//   build/bench/grasp_bench --defaults-only # only the noise 0/1/2 rows with the defaults (and aperture_m 0)
//   build/bench/grasp_bench --solver-rows   # noise 0/1/2 with the solver alternatives
//   build/bench/grasp_bench --fitted        # grasps on sq-fit models of generated views (+ YCB)
//   build/bench/grasp_bench --fitted-variants  # the same with other grasp options
//   build/bench/grasp_bench --fitted-view   # the viewpoint option's cone angle and starts
//   build/bench/grasp_bench --fitted-camera # the fit given the camera too (sq-fit --viewpoint)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <ctime>
#include <vector>

#include "sq/eval/grasp_eval.h"
#include "sq/eval/scene.h"
#include "sq/eval/synthetic_view.h"
#include "sq/fit/fit.h"
#include "sq/grasp/grasp.h"
#include "sq/grasp/robot.h"
#include "sq/io/mesh_io.h"

namespace {

using namespace sq;

const RobotDescription& Icub() {
  static const RobotDescription robot = [] {
    // Run from the source tree, build/ or build/bench/.
    auto r = ReadRobotFile("robot/icub.yaml");
    if (!r.ok()) r = ReadRobotFile("../robot/icub.yaml");
    if (!r.ok()) r = ReadRobotFile("../../robot/icub.yaml");
    if (!r.ok()) {
      std::fprintf(stderr, "grasp_bench: %s (run from the source or build directory)\n", r.status().message().c_str());
      std::exit(1);
    }
    return *r;
  }();
  return robot;
}

// Rows "noise k" use fit-like model errors: level k scales sizes by N(0, 5k %), moves the centre by N(0, 3k mm) per
// axis and turns it by N(0, 0.05k rad).
Superquadric Model(const Superquadric& truth, int level, std::uint64_t seed) {
  return level == 0 ? truth : PerturbSuperquadric(truth, 0.05 * level, 0.003 * level, 0.05 * level, seed);
}

// Process CPU time [ms]: the machine is shared, so wall times are inflated by the load.
double CpuMs() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return 1e3 * ts.tv_sec + 1e-6 * ts.tv_nsec;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// The model from sq-fit's library (with the table as support plane) on a partial view of the truth
// seen from the iCub's head (camera 0.3 m above the waist, looking at the object), 1000 points,
// Gaussian noise sigma.
Superquadric FittedModel(const Superquadric& truth, double sigma_m, std::uint64_t seed) {
  PartialViewOptions v;
  v.camera_position = Vector3d(0.0, 0.0, 0.3);
  v.num_points = 1000;
  v.noise_sigma_m = sigma_m;
  v.seed = seed;
  FitOptions fo;
  fo.support.plane = IcubTable();  // as sq-fit --table
  auto fit = FitSuperquadric(MakePartialView(truth, v).cloud, fo);
  return fit.ok() ? fit->superquadric : truth;
}

void Sweep(const char* label, const GraspOptions& o, int poses, int noise, double view_sigma_m = -1.0) {
  const Plane table = IcubTable();
  int n = 0, ok = 0, palm = 0, above = 0, centred = 0, reach = 0, feasible = 0;
  std::vector<double> times, cpu_per_hand;
  for (const TableScene& s : MakeTableScenes(poses)) {
    const Superquadric model =
        view_sigma_m >= 0.0 ? FittedModel(s.truth, view_sigma_m, 2000 + n) : Model(s.truth, noise, 1000 + n);
    const double c0 = CpuMs();
    const GraspResult r = ComputeGrasps(model, table, Icub(), {"right", "left"}, o);
    cpu_per_hand.push_back((CpuMs() - c0) / 2.0);
    ++n;
    for (const auto& g : r.grasps) times.push_back(g.time_ms);
    if (r.best < 0) continue;
    ++feasible;
    const GraspCandidate& g = r.grasps[r.best];
    const GraspCheck c = CheckGrasp(g, *Icub().FindHand(g.hand), s.truth, table);
    ok += c.ok;
    palm += c.palm_outside;
    above += c.above_table;
    centred += c.centred;
    reach += c.reachable;
  }
  auto pct = [&](int k) { return 100.0 * k / std::max(n, 1); };
  std::printf("%-34s noise %d  scenes %3d  ok %5.1f %%  palm out %5.1f  above table %5.1f  centred %5.1f  "
              "reachable %5.1f  feasible %5.1f  | time per hand median %6.1f ms, max %6.1f ms (wall); CPU per hand "
              "median %6.1f ms, max %6.1f ms\n",
              label, noise, n, pct(ok), pct(palm), pct(above), pct(centred), pct(reach), pct(feasible), Median(times),
              times.empty() ? 0.0 : *std::max_element(times.begin(), times.end()), Median(cpu_per_hand),
              cpu_per_hand.empty() ? 0.0 : *std::max_element(cpu_per_hand.begin(), cpu_per_hand.end()));
  std::fflush(stdout);
}

// The shapes of the fitted-model rows: the six objects of the paper's experiment (scene.h), other
// superquadric shapes, and (set "ycb") the YCB meshes of ../shared/data when present.
std::vector<ShapeSpec> FitShapes(const std::string& set) {
  std::vector<ShapeSpec> shapes;
  if (set == "ycb") {
    for (const char* name : {"YcbCrackerBox", "YcbGelatinBox", "YcbMasterChefCan", "YcbMustardBottle", "YcbPottedMeatCan",
                             "YcbFoamBrick", "YcbPowerDrill", "YcbBanana"}) {
      const std::string path = std::string(SQ_SHARED_DATA_DIR) + "/ycb/" + name + "/textured_simple_reoriented.obj";
      if (!std::filesystem::exists(path)) continue;
      auto mesh = ReadMesh(path);
      if (!mesh.ok()) continue;
      ShapeSpec s;
      s.name = name;
      s.mesh = std::move(*mesh);
      s.mesh_path = path;
      shapes.push_back(std::move(s));
    }
    return shapes;
  }
  shapes = PaperObjects();
  struct Other {
    const char* name;
    Vector3d size;
    Eigen::Vector2d eps;
  };
  for (const Other& o : {Other{"juice_bottle", {0.03, 0.03, 0.09}, {0.2, 1.0}}, Other{"jello_box", {0.045, 0.04, 0.02}, {0.1, 0.1}},
                         Other{"tall_box", {0.03, 0.03, 0.11}, {0.1, 0.1}}, Other{"octahedron", {0.04, 0.04, 0.05}, {1.6, 1.6}},
                         Other{"wide_box", {0.08, 0.05, 0.025}, {0.2, 0.2}}}) {
    ShapeSpec s;
    s.name = o.name;
    Superquadric q;
    q.size = o.size;
    q.epsilon = o.eps;
    s.superquadric = q;
    shapes.push_back(s);
  }
  return shapes;
}

// `viewpoint`: GraspOptions::viewpoint.position_root = the scene's camera position (as sq-grasp --viewpoint);
// `fit_viewpoint`: FitOptions::coverage.viewpoint = the same camera (as sq-fit --viewpoint).
// Grasps on models FITTED by sq-fit's library (defaults, with the scene's table as the support
// plane, as `sq-fit --table`) to generated partial views (scene.h: the iCub's eye camera, exact ray
// casting, Gaussian noise), judged against the TRUE shape. Failures go to stderr with the checks
// that failed.
void FitSweep(const char* label, const GraspOptions& o, const std::string& set, int trials, double noise_m,
              bool viewpoint = false, bool fit_viewpoint = false) {
  const std::vector<ShapeSpec> shapes = FitShapes(set);
  if (shapes.empty()) {
    std::printf("%-34s (no shapes: ../shared/data/ycb absent)\n", label);
    return;
  }
  int n = 0, ok = 0, palm = 0, above = 0, centred = 0, reach = 0, feasible = 0, no_fit = 0;
  std::vector<double> times, cpu_per_hand;
  for (int trial = 0; trial < trials; ++trial) {
    for (const ShapeSpec& shape : shapes) {
      SceneOptions so;
      so.noise_sigma_m = noise_m;
      so.seed = 1 + trial;
      auto scene = MakeScene(shape, so);
      ++n;
      if (!scene.ok()) {
        ++no_fit;
        continue;
      }
      FitOptions fo;
      fo.support.plane = scene->table;
      if (fit_viewpoint) fo.coverage.viewpoint = scene->camera.position();
      auto fit = FitSuperquadric(scene->cloud, fo);
      if (!fit.ok()) {
        ++no_fit;
        std::fprintf(stderr, "  %s %s/%d: no fit: %s\n", label, shape.name.c_str(), trial, fit.status().message().c_str());
        continue;
      }
      GraspOptions go = o;
      if (viewpoint) go.viewpoint.position_root = scene->camera.position();  // as sq-grasp --viewpoint
      const double c0 = CpuMs();
      const GraspResult r = ComputeGrasps(fit->superquadric, scene->table, Icub(), {"right", "left"}, go);
      cpu_per_hand.push_back((CpuMs() - c0) / 2.0);
      for (const auto& g : r.grasps) times.push_back(g.time_ms);
      if (r.best < 0) {
        std::fprintf(stderr, "  %s %s/%d: no feasible grasp: %s\n", label, shape.name.c_str(), trial, r.message.c_str());
        continue;
      }
      ++feasible;
      const GraspCandidate& g = r.grasps[r.best];
      const GraspCheck c = CheckGrasp(g, *Icub().FindHand(g.hand), scene->truth, scene->table);
      ok += c.ok;
      palm += c.palm_outside;
      above += c.above_table;
      centred += c.centred;
      reach += c.reachable;
      if (!c.ok) {
        const Vector3d dc = fit->superquadric.center - scene->truth.Centroid();
        const Superquadric& m = fit->superquadric;
        const Vector3d tb = scene->truth.box_size();
        std::fprintf(stderr,
                     "  %s %s/%d: %s%s%s%s(hand %s, view %s %.0f deg from d, palm F %.3f, table %.4f m, offset %.4f m on truth, %.4f on model; "
                     "fit rms %.4f m, model centre - true centroid (%.3f %.3f %.3f), model size (%.3f %.3f %.3f), "
                     "true box (%.3f %.3f %.3f))\n",
                     label, shape.name.c_str(), trial, c.palm_outside ? "" : "palm-inside ",
                     c.above_table ? "" : "below-table ", c.centred ? "" : "off-centre ", c.reachable ? "" : "unreachable ",
                     g.hand.c_str(), !g.view_angle_rad ? "none" : g.view_aligned ? "aligned" : "dropped",
                     g.view_angle_rad.value_or(0.0) * 180 / M_PI,
                     c.palm_inside_outside, c.table_clearance_m, c.centre_offset_m, g.centre_offset_m,
                     fit->rms_distance, dc.x(), dc.y(), dc.z(), m.size.x(), m.size.y(), m.size.z(), tb.x(), tb.y(), tb.z());
      }
    }
  }
  auto pct = [&](int k) { return 100.0 * k / std::max(n, 1); };
  std::printf("%-34s noise %.0f mm  scenes %3d  ok %5.1f %%  palm out %5.1f  above table %5.1f  centred %5.1f  "
              "reachable %5.1f  feasible %5.1f  no fit %d | time per hand median %6.1f ms (wall); CPU per hand median "
              "%6.1f ms, max %6.1f ms\n",
              label, noise_m * 1e3, n, pct(ok), pct(palm), pct(above), pct(centred), pct(reach), pct(feasible), no_fit,
              Median(times), Median(cpu_per_hand),
              cpu_per_hand.empty() ? 0.0 : *std::max_element(cpu_per_hand.begin(), cpu_per_hand.end()));
  std::fflush(stdout);
}

void BM_GraspPerHand(benchmark::State& state) {
  const std::vector<TableScene> scenes = MakeTableScenes(1);
  GraspOptions o;
  o.starts.count = static_cast<int>(state.range(0));
  std::size_t k = 0;
  std::vector<double> times;
  for (auto _ : state) {
    const TableScene& s = scenes[k++ % scenes.size()];
    const GraspResult r = ComputeGrasps(s.truth, IcubTable(), Icub(), {"right"}, o);
    times.push_back(r.grasps[0].time_ms);
    benchmark::DoNotOptimize(r.best);
  }
  state.counters["median_time_ms"] = Median(times);
}
BENCHMARK(BM_GraspPerHand)->Arg(1)->Arg(8)->Unit(benchmark::kMillisecond)->Iterations(20);

}  // namespace

int main(int argc, char** argv) {
  bool fitted_camera = false;
  bool tables = true, fit_only = false, defaults_only = false, solver_rows = false, fitted_rows = false, fitted_variants = false, fitted_view = false;
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--no-tables") tables = false;
    if (std::string(argv[i]) == "--fit-rows-only") fit_only = true;
    if (std::string(argv[i]) == "--defaults-only") defaults_only = true;
    if (std::string(argv[i]) == "--solver-rows") solver_rows = true;
    if (std::string(argv[i]) == "--fitted") fitted_rows = true;
    if (std::string(argv[i]) == "--fitted-variants") fitted_variants = true;
    if (std::string(argv[i]) == "--fitted-view") fitted_view = true;
    if (std::string(argv[i]) == "--fitted-camera") fitted_camera = true;
  }
  benchmark::Initialize(&argc, argv);
  if (fit_only) {
    Sweep("sq-fit on a view, sigma 1 mm", GraspOptions{}, 4, 0, 0.001);
    Sweep("sq-fit on a view, sigma 3 mm", GraspOptions{}, 4, 0, 0.003);
    return 0;
  }
  if (defaults_only) {
    for (int noise : {0, 1, 2}) Sweep("defaults", GraspOptions{}, 4, noise);
    GraspOptions no_aperture;  // no width preference: the starts and `best` by the cones and cost alone
    no_aperture.hand.aperture_m = 0.0;
    for (int noise : {0, 1, 2}) Sweep("defaults, aperture_m 0", no_aperture, 4, noise);
    return 0;
  }
  if (fitted_rows) {
    for (double noise : {0.0, 0.001, 0.002}) FitSweep("fitted: paper objects + others", GraspOptions{}, "sq", 3, noise);
    for (double noise : {0.0, 0.001, 0.002}) FitSweep("fitted: YCB meshes", GraspOptions{}, "ycb", 3, noise);
    for (double noise : {0.0, 0.001, 0.002})
      FitSweep("fitted, viewpoint: paper + others", GraspOptions{}, "sq", 3, noise, true);
    for (double noise : {0.0, 0.001, 0.002}) FitSweep("fitted, viewpoint: YCB meshes", GraspOptions{}, "ycb", 3, noise, true);
    return 0;
  }
  if (fitted_camera) {  // the fit also knows the camera (sq-fit --viewpoint), without and with sq-grasp's
    for (double noise : {0.0, 0.001, 0.002})
      FitSweep("fit viewpoint: paper + others", GraspOptions{}, "sq", 3, noise, false, true);
    for (double noise : {0.0, 0.001, 0.002}) FitSweep("fit viewpoint: YCB meshes", GraspOptions{}, "ycb", 3, noise, false, true);
    for (double noise : {0.0, 0.001, 0.002})
      FitSweep("fit+grasp viewpoint: paper + others", GraspOptions{}, "sq", 3, noise, true, true);
    for (double noise : {0.0, 0.001, 0.002})
      FitSweep("fit+grasp viewpoint: YCB meshes", GraspOptions{}, "ycb", 3, noise, true, true);
    return 0;
  }
  if (fitted_view) {
    struct Variant {
      const char* label;
      double cone_deg;
      int view_starts;
    };
    for (const Variant& v : {Variant{"fitted, view cone 30 deg", 30, 2}, Variant{"fitted, view cone 60 deg", 60, 2},
                             Variant{"fitted, view cone 45 deg, 1 start", 45, 1},
                             Variant{"fitted, view cone 45 deg, 8 starts", 45, 8}}) {
      GraspOptions o;
      o.viewpoint.half_angle_rad = v.cone_deg * M_PI / 180.0;
      o.viewpoint.starts = v.view_starts;
      for (const char* set : {"sq", "ycb"})
        for (double noise : {0.0, 0.001, 0.002}) FitSweep((std::string(v.label) + " " + set).c_str(), o, set, 3, noise, true);
    }
    return 0;
  }
  if (fitted_variants) {
    GraspOptions no_c;
    no_c.centring.tolerance_m = 0.0;
    GraspOptions palm15;
    palm15.hand.palm_clearance_m = 0.015;
    GraspOptions palm20;
    palm20.hand.palm_clearance_m = 0.02;
    const std::pair<const char*, GraspOptions> variants[] = {
        {"fitted: no centring constraint", no_c}, {"fitted: palm clearance 15 mm", palm15}, {"fitted: palm clearance 20 mm", palm20}};
    for (const auto& [label, o] : variants)
      for (const char* set : {"sq", "ycb"})
        for (double noise : {0.0, 0.001, 0.002}) FitSweep((std::string(label) + " " + set).c_str(), o, set, 3, noise);
    return 0;
  }
  if (solver_rows) {
    GraspOptions gn;
    gn.solver.hessian = GraspHessian::kGaussNewton;
    GraspOptions mono;
    mono.solver.adaptive_mu = false;
    GraspOptions rows;
    rows.table.exact_constraint = false;
    GraspOptions stop2;
    stop2.starts.stop_after_reachable = 2;
    for (int noise : {0, 1, 2}) Sweep("stop after 2 reachable starts", stop2, 4, noise);
    for (int noise : {0, 1, 2}) Sweep("Hessian: Gauss-Newton cost", gn, 4, noise);
    for (int noise : {0, 1, 2}) Sweep("mu monotone", mono, 4, noise);
    for (int noise : {0, 1, 2}) Sweep("table: one row per point", rows, 4, noise);
    return 0;
  }
  if (tables) {
    const GraspOptions defaults;
    std::printf("grasp_bench: %zu scenes per sweep row with 4 poses (10 shapes), both hands, best judged "
                "against the true shape\n", MakeTableScenes(4).size());
    for (int noise : {0, 1, 2}) Sweep("defaults", defaults, 4, noise);
    Sweep("sq-fit on a view, sigma 1 mm", defaults, 4, 0, 0.001);
    Sweep("sq-fit on a view, sigma 3 mm", defaults, 4, 0, 0.003);
    for (double noise : {0.0, 0.001, 0.002}) FitSweep("fitted: paper objects + others", defaults, "sq", 3, noise);
    for (double noise : {0.0, 0.001, 0.002}) FitSweep("fitted: YCB meshes", defaults, "ycb", 3, noise);
    GraspOptions f = defaults;
    f.cost = GraspCost::kInsideOutside;
    Sweep("cost (F - 1)^2 (paper form)", f, 4, 1);
    for (int starts : {1, 2, 4}) {
      GraspOptions s = defaults;
      s.starts.count = starts;
      Sweep(("starts " + std::to_string(starts)).c_str(), s, 4, 1);
    }
    GraspOptions all = defaults;
    all.starts.stop_after_reachable = 0;
    Sweep("starts 8, no early stop", all, 4, 1);
    GraspOptions c = defaults;
    c.centring.weight = 0.0;
    Sweep("no centring term (Eq. 3 alone)", c, 4, 1);
    GraspOptions m = defaults;
    m.solver.dense_kkt_solver = false;
    Sweep("MUMPS linear solver", m, 2, 1);
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
