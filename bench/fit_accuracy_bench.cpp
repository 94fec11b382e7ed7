// The accuracy table of sq-fit (docs/results.md, "sq-fit accuracy"): single partial views of posed superquadrics
// with known truth, scored by the symmetric Chamfer distance between the full closed fitted and
// true surfaces (SuperquadricChamfer), so that the occluded side counts.
//
// Shapes (sq/eval/accuracy_scenes.h, shared with the tests): six sizes x four exponent pairs (box,
// cylinder, ellipsoid, rounded box) = 24, each in a random pose seen from a random direction
// 0.3-0.5 m away. The paper's Table I sizes are not reproduced here; the six sizes span 3-12 cm
// semi-axes. Conditions: clean, 2 mm Gaussian noise,
// 10 % uniform outliers (clean surface), 10 % outliers with 2 mm noise, and 20 % and 40 %
// uniform outliers on a clean surface (`out20`, `out40`).
//
// Usage: fit_accuracy_bench [seeds=tune|report|N|N-M,...] [points=200,1000,5000] [solver=lm|ceres|ipopt]
//        [cost=fe1|euclidean|radial|eq2] [size_penalty=0.1] [viewpoint=1|0] [coverage_weight=1] [coverage_samples=6] [coverage_dead_zone=3] [coverage_cap=0.05] [clamp=2.5] [estimate=1|0] [depth_bound=1|0] [touch=1|0] [candidate_points=200] [start_e1=1] [start_e2=1] [loss=cauchy|huber|none] [loss_scale=0.02] [restarts=1|0]
//        [max_points=N] [hessian=gauss-newton|lbfgs] [conditions=clean,noise,outliers,both,out20,out40]
//        [verbose=0|1] [shapes=0|1] [quick=0|1] [robust=0|1] [robust_rounds=3] [robust_iterations=15]
//        [core_factor=1.5] [core_k=8] [core_min=0.1] [keep_loss=1] [switch=1] [switch_points=300]
//        [denoise_k=30] [denoise_min=0.1] [diamond=1.5] [only=NAME] [candidate_tolerance=1e-4] [tolerance=1e-6] [scenes=random|table] [plane=0|1]
// The FitOptions keys are the knobs of bench_util.h (FitKnobs), the same in fit_generators_bench,
// which also spells denoise_k, denoise_min, size_penalty and sparse_k as denoise, denoise_noise,
// size_prior and sparse; an unknown key or a value its field does not take exits 2.
// seeds: tune (seed 1, what the defaults were tuned on), report (seed 1000, held out from tuning),
// or a comma-separated list of seeds and ranges (seeds=2-6: five more draws of the 24 shapes, 120
// views, tuned on by nobody); the rows pool every view of every seed.
// scenes=table stands every shape upright on the table z = 0 (random yaw) and views it from above
// and in front, looking down 60 degrees from 0.3-0.5 m (the iCub's view of a table top); plane=1
// then gives the fit that table (FitOptions::support.plane).
// Prints one row per (points, condition): median / 90th percentile / max Chamfer [mm], median
// and 90th percentile wall time of a fit [ms], median thread CPU time of a fit [ms] (the better
// figure on a loaded machine), median iterations. shapes=1 adds the Chamfer of every shape.
#include <time.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "bench_util.h"
#include "sq/core/plane.h"
#include "sq/eval/accuracy_scenes.h"
#include "sq/fit/fit.h"
#include "sq/fit/fit_cost.h"
#include "sq/fit/fit_support.h"
#include "sq/metrics/metrics.h"

namespace {

using sq::bench::Percentile;
using sq::bench::Split;

double ThreadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * t.tv_sec + 1e-6 * t.tv_nsec;
}

// The outlier share of a condition: outliers/both 10 %, outNN NN %.
double OutlierFraction(const std::string& cond) {
  if (cond == "outliers" || cond == "both") return 0.1;
  if (cond.rfind("out", 0) == 0) return 0.01 * std::atof(cond.c_str() + 3);
  return 0.0;
}

}  // namespace

int main(int argc, char** argv) {
  std::map<std::string, std::string> args = {{"seeds", "tune"},   {"points", "200,1000,5000"},
                                             {"conditions", "clean,noise,outliers"},
                                             {"verbose", "0"},      {"scenes", "random"},
                                             {"plane", "0"}};
  sq::FitOptions options;
  if (!sq::bench::ParseBenchArgs(argc, argv, {"viewpoint", "shapes", "quick", "only"}, &args, &options)) return 2;
  // viewpoint=1 (default): every fit gets its scene's camera (FitOptions::coverage.viewpoint).
  const bool use_viewpoint = !args.count("viewpoint") || args["viewpoint"] == "1";
  const bool verbose = args["verbose"] == "1";
  // Tuning and reporting use disjoint seeds (scenes and views); a list pools several draws.
  std::vector<std::uint64_t> seeds;
  for (const std::string& token : Split(args["seeds"])) {
    if (token == "tune" || token == "report") {
      seeds.push_back(token == "report" ? sq::kAccuracyReportSeed : sq::kAccuracyTuneSeed);
      continue;
    }
    char* end = nullptr;
    const unsigned long first = std::strtoul(token.c_str(), &end, 10);
    unsigned long last = first;
    if (end != token.c_str() && *end == '-') last = std::strtoul(end + 1, &end, 10);
    if (token.empty() || *end != '\0' || !std::isdigit(static_cast<unsigned char>(token[0])) || last < first ||
        last - first > 10000) {
      std::fprintf(stderr, "seeds: expected tune, report, N or N-M separated by commas, got '%s'\n", token.c_str());
      return 2;
    }
    for (unsigned long seed = first; seed <= last; ++seed) seeds.push_back(seed);
  }
  if (seeds.empty()) {
    std::fprintf(stderr, "seeds: expected at least one seed\n");
    return 2;
  }

  const bool table = args["scenes"] == "table";
  std::vector<sq::AccuracyScene> scenes;
  std::vector<std::string> labels;  // the shape's name, after "<seed>:" when several seeds are pooled
  for (std::uint64_t seed : seeds) {
    for (sq::AccuracyScene& sc : table ? sq::AccuracyBenchTableScenes(seed) : sq::AccuracyBenchScenes(seed)) {
      labels.push_back(seeds.size() > 1 ? std::to_string(seed) + ":" + sc.name : sc.name);
      scenes.push_back(std::move(sc));
    }
  }
  if (args["plane"] == "1") options.support.plane = sq::Plane{};  // z = 0, normal +z
  std::printf("# scenes=%s plane=%s\n", table ? "table" : "random", args["plane"].c_str());
  std::printf(
      "# %zu views, seeds=%s solver=%s cost=%s loss=%s loss_scale=%g size_penalty=%g restarts=%d max_points=%zu "
      "hessian=%s robust=%d viewpoint=%d\n",
      scenes.size(), args["seeds"].c_str(), sq::FitSolverName(options.solve.solver),
      sq::FitCostName(options.solve.cost), sq::FitLossName(options.loss.kind), options.loss.scale,
      options.size_prior.weight, options.candidates.restarts ? 1 : 0, options.sampling.max_points,
      sq::FitHessianName(options.solve.ipopt_hessian), options.robust.enabled ? 1 : 0, use_viewpoint ? 1 : 0);
  const bool per_shape = args["shapes"] == "1";
  // quick=1: 4,000 / 20,000 Chamfer samples (as the tests) instead of 20,000 / 100,000, for
  // tuning runs; reported figures use the default.
  const bool quick = args["quick"] == "1";
  std::printf("%-7s %-9s %8s %8s %8s %9s %9s %9s %6s %5s %7s\n", "points", "condition", "med_mm", "p90_mm", "max_mm",
              "med_ms", "p90_ms", "cpu_ms", "iters", "fail", "kevals");
  for (const std::string& pts : Split(args["points"])) {
    for (const std::string& cond : Split(args["conditions"])) {
      std::vector<double> chamfer_mm, time_ms, cpu_ms, iterations, low_mm, work_k;
      std::string shape_line;
      int failures = 0;
      for (std::size_t k = 0; k < scenes.size(); ++k) {
        const sq::AccuracyScene& sc = scenes[k];
        if (args.count("only") && sc.name != args["only"]) continue;  // one shape, e.g. only=box_5
        const sq::PartialView pv =
            sq::AccuracyBenchView(sc, std::strtoul(pts.c_str(), nullptr, 10),
                                  (cond == "noise" || cond == "both") ? 0.002 : 0.0, OutlierFraction(cond));
        if (use_viewpoint) options.coverage.viewpoint = sc.camera;
        const double cpu_start = ThreadCpuMs();
        auto fit = sq::FitSuperquadric(pv.cloud, options);
        const double cpu = ThreadCpuMs() - cpu_start;
        if (!fit.ok()) {
          ++failures;
          if (verbose) std::printf("  %s: %s\n", labels[k].c_str(), fit.status().message().c_str());
          chamfer_mm.push_back(1e3);
          continue;
        }
        const double c = 1e3 * (quick ? sq::SuperquadricChamfer(fit->superquadric, sc.truth, 4000, 20000)
                                      : sq::SuperquadricChamfer(fit->superquadric, sc.truth))
                                   .symmetric;
        chamfer_mm.push_back(c);
        cpu_ms.push_back(cpu);
        work_k.push_back(1e-3 * fit->point_evaluations);
        if (per_shape) {
          char buf[64];
          std::snprintf(buf, sizeof buf, " %s=%.1f", labels[k].c_str(), c);
          shape_line += buf;
        }
        if (table) low_mm.push_back(1e3 * sq::LowestPointHeight(fit->superquadric, sq::Plane{}));
        time_ms.push_back(fit->time_ms);
        iterations.push_back(fit->iterations);
        // Mean robust loss of the radial distance, for the fit and for the truth: a truth
        // cheaper than the fit means the solver stopped in a local minimum.
        auto robust_cost = [&](const sq::Superquadric& m) {
          double sum = 0.0;
          const double c = options.loss.scale * fit->scale_m;
          for (const auto& p : pv.cloud.points)
            sum += sq::RobustLoss(options.loss.kind, c, sq::RadialDistance(m.size, m.epsilon, m.ObjectFromWorld(p)));
          return sum / pv.cloud.size() / (fit->scale_m * fit->scale_m);
        };
        if (verbose)
          std::printf("  cost fit %.3g truth %.3g\n", robust_cost(fit->superquadric), robust_cost(sc.truth));
        if (verbose)
          std::printf("  %-12s chamfer %.2f mm  e=(%.2f %.2f) size=(%.1f %.1f %.1f) mm  %s cand %d/%d  %.1f ms\n",
                      labels[k].c_str(), c, fit->superquadric.epsilon[0], fit->superquadric.epsilon[1],
                      1e3 * fit->superquadric.size[0], 1e3 * fit->superquadric.size[1],
                      1e3 * fit->superquadric.size[2], fit->status.c_str(), fit->best_candidate, fit->restarts,
                      fit->time_ms);
      }
      std::printf("%-7s %-9s %8.2f %8.2f %8.2f %9.2f %9.2f %9.2f %6.0f %5d %7.1f\n", pts.c_str(), cond.c_str(),
                  Percentile(chamfer_mm, 0.5), Percentile(chamfer_mm, 0.9),
                  *std::max_element(chamfer_mm.begin(), chamfer_mm.end()),
                  time_ms.empty() ? 0.0 : Percentile(time_ms, 0.5), time_ms.empty() ? 0.0 : Percentile(time_ms, 0.9),
                  cpu_ms.empty() ? 0.0 : Percentile(cpu_ms, 0.5),
                  iterations.empty() ? 0.0 : Percentile(iterations, 0.5), failures,
                  work_k.empty() ? 0.0 : Percentile(work_k, 0.5));
      if (per_shape) std::printf("       %s\n", shape_line.c_str());
      if (!low_mm.empty())
        std::printf("        lowest point above the table [mm]: median %.2f, 10th percentile %.2f, min %.2f\n",
                    Percentile(low_mm, 0.5), Percentile(low_mm, 0.1), *std::min_element(low_mm.begin(), low_mm.end()));
      std::fflush(stdout);
    }
  }
  return 0;
}
