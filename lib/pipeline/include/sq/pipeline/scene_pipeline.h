// One benchmark scene end to end, in process: scene -> (sq-filter's chain when the cloud holds the
// table) -> fit with each solver (above the table) -> grasps of the robot's hands -> scores against
// the truth. The same steps as the Makefile's per-step programs (scripts/Makefile), without a
// process start per step, for batches of thousands of scenes (sq-eval batch).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sq/eval/scene.h"
#include "sq/eval/score.h"
#include "sq/filter/filter.h"
#include "sq/fit/fit.h"
#include "sq/fit/parts.h"
#include "sq/grasp/grasp.h"
#include "sq/grasp/grasp_parts.h"
#include "sq/grasp/robot.h"

namespace sq {

struct ScenePipelineOptions {
  // The scene; its seed is set per scene by the caller. With table_radius_m > 0 the cloud holds
  // the visible table around the object and `filter` should be on.
  SceneOptions scene;
  // Run FilterScene (sq-filter's chain) on the cloud first: its support plane is what the fit and
  // the grasp are given, its object cluster what the fit sees. The plane's `up` is set to the
  // scene table's normal (as `sq-filter --up 0,0,1` in the iCub root frame). Default off.
  bool filter = false;
  FilterOptions filter_options;
  // Give the fit the support plane (the filter's, or the scene's table without the filter: the
  // plane sq-filter would estimate), so that the model stays above the table (FitOptions::
  // support.plane). Default true.
  bool fit_above_table = true;
  // Give the fit the scene's camera position (FitOptions::coverage.viewpoint, as `sq-fit --viewpoint`
  // auto on the scene's PCD): its visible-coverage term. Default on: on 300 random scenes at 2 mm
  // noise the Chamfer median / p90 drops from 3.86 / 8.67 to 2.38 / 6.14 mm, about the same at 0
  // and 1 mm (sq-eval batch --first 2000 --count 300 --objects random, with --no-fit-viewpoint).
  bool fit_viewpoint = true;
  // One fit (and its grasps and scores) per solver, in this order; at least one. Default lm, as
  // FitOptions (sq-fit).
  std::vector<FitSolver> solvers = {FitSolver::kLm};
  FitOptions fit;  // `solve.solver` and `support.plane` are set per run
  // Also fit a multi-superquadric model per solver (FitParts, each part with that solver's
  // options, as `sq-fit --parts`), grasp it with ComputePartsGrasps and score it with
  // ScoreFitParts / ScorePartsGraspDocument: one more line per solver, right after its single-fit
  // line, labelled "SOLVER+parts" (as `sq-eval score` labels a parts model), its fit time the
  // single fit's plus the parts'. Default off.
  bool parts = false;
  PartsOptions parts_options;
  // Grasps for `hands` with this robot when set (not owned; must outlive the call).
  const RobotDescription* robot = nullptr;
  std::vector<std::string> hands = {"right", "left"};
  GraspOptions grasp;
  FitScoreOptions fit_score;
  GraspScoreOptions grasp_score;
};

// CPU time of the calling thread per stage [ms] (what a shared machine's load does not inflate),
// and wall time of the whole scene.
struct StageTimes {
  double scene_ms = 0, filter_ms = 0, fit_ms = 0, grasp_ms = 0, score_ms = 0, wall_ms = 0;
  StageTimes& operator+=(const StageTimes& o);
  nlohmann::json ToJson() const;  // {"scene_cpu_ms", ..., "wall_ms"}
};

struct SceneEvaluation {
  // One document per solver (two with `parts`): the score document of `sq-eval score` ({"scene", "object", "solver",
  // "fit": {...}, "grasp": {...}}) plus "filter" (counts, plane) and "cpu_ms" (this solver's fit,
  // grasp and score; the scene and filter stages, shared by the solvers, are on the first line).
  std::vector<nlohmann::json> lines;
  // With a robot: the grasp document behind each line (as sq-grasp writes it), and the scene's
  // truth file (as `sq-eval scene --truth` writes it), for judging the grasps elsewhere
  // (`sq-eval batch --simulate`).
  std::vector<nlohmann::json> grasp_docs;
  nlohmann::json truth;
  StageTimes times;  // the whole scene, every solver
  int failed_fits = 0;
};

// Fails only on bad options or an unusable true shape (the camera sees nothing); a failed filter,
// fit or grasp is a result recorded in the lines (a failed fit scores IoU 0 and no Chamfer).
// `scene_name` is recorded as "scene".
Expected<SceneEvaluation> EvaluateScene(const ShapeSpec& shape, const std::string& scene_name,
                                        const ScenePipelineOptions& options);

// CPU time of the calling thread [ms] (CLOCK_THREAD_CPUTIME_ID).
double ThreadCpuMs();

}  // namespace sq
