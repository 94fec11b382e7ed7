#include "sq/pipeline/scene_pipeline.h"

#include <chrono>
#include <algorithm>
#include <ctime>

#include "sq/io/json_io.h"

namespace sq {

double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

StageTimes& StageTimes::operator+=(const StageTimes& o) {
  scene_ms += o.scene_ms;
  filter_ms += o.filter_ms;
  fit_ms += o.fit_ms;
  grasp_ms += o.grasp_ms;
  score_ms += o.score_ms;
  wall_ms += o.wall_ms;
  return *this;
}

nlohmann::json StageTimes::ToJson() const {
  return {{"scene_cpu_ms", scene_ms}, {"filter_cpu_ms", filter_ms}, {"fit_cpu_ms", fit_ms},
          {"grasp_cpu_ms", grasp_ms}, {"score_cpu_ms", score_ms},   {"wall_ms", wall_ms}};
}

namespace {

// Thread CPU time [ms] since construction or the previous call: the per-stage times of a scene.
class CpuLap {
 public:
  double operator()() {
    const double now = ThreadCpuMs(), d = now - last_;
    last_ = now;
    return d;
  }

 private:
  double last_ = ThreadCpuMs();
};

// The multi-superquadric line of one solver (ScenePipelineOptions::parts): FitParts on the cloud
// the single fit saw, each part fitted with the same options; grasped and scored as sq-grasp and
// sq-eval score do a parts model. `single` is that solver's single fit, `single_fit_ms` its CPU
// time (the parts model's fit time includes it, as `sq-eval score` counts it). A model of one
// part is grasped as sq-grasp grasps it, through the single fit: `single_grasp_doc` (computed in
// `single_grasp_ms`) is that solver's grasp document.
nlohmann::json PartsLine(const Scene& scene, const std::string& object, const std::string& scene_name,
                         const PointCloud* cloud, const std::optional<Plane>& plane, const Expected<FitResult>& single,
                         const FitOptions& fit_options, double single_fit_ms, const nlohmann::json& single_grasp_doc,
                         double single_grasp_ms, const ScenePipelineOptions& o,
                         const std::vector<Vector3d>& truth_samples, const std::vector<Vector3d>& grasp_samples,
                         SceneEvaluation* ev) {
  StageTimes st;

  CpuLap lap;
  const std::string solver = std::string(FitSolverName(fit_options.solve.solver)) + "+parts";
  Expected<PartsResult> split = single.ok() ? Expected<PartsResult>(Infeasible("no parts")) : single.status();
  if (single.ok()) split = FitParts(*cloud, PartFitterFor(fit_options), o.parts_options);
  std::vector<Superquadric> models;
  if (split.ok())
    for (const auto& part : split->parts) models.push_back(part.model);
  st.fit_ms = single_fit_ms + lap();

  nlohmann::json grasp_doc = {{"best", -1}, {"grasps", nlohmann::json::array()}};
  if (o.robot != nullptr) {
    if (models.size() == 1) {
      grasp_doc = single_grasp_doc;
      st.grasp_ms = single_grasp_ms;
    } else if (!models.empty()) {
      const PartsGraspResult grasps = ComputePartsGrasps(models, plane, *o.robot, o.hands, o.grasp);
      grasp_doc = PartsGraspResultToJson(grasps, models, plane, Isometry3d::Identity());
    }
    st.grasp_ms += lap();
  }

  nlohmann::json fit_score = {{"status", "failed"}, {"chamfer_m", nullptr}, {"iou", 0.0}};
  if (!models.empty()) {
    fit_score = (models.size() == 1 ? ScoreFit(scene.truth, models[0], o.fit_score, &truth_samples)
                                    : ScoreFitParts(scene.truth, models, o.fit_score))
                    .ToJson();
    const nlohmann::json info = single->ToJson()["fit"];
    for (const auto& [key, value] : info.items()) fit_score[key] = value;
    fit_score["solver"] = solver;
    fit_score["time_ms"] = single->time_ms + split->time_ms;
    fit_score["parts"] = models.size();
    fit_score["parts_stats"] = split->ToJson();
  } else {
    ++ev->failed_fits;
    fit_score["solver"] = solver;
    fit_score["message"] = split.status().message();
  }
  nlohmann::json line = {{"scene", scene_name}, {"object", object}, {"solver", solver}, {"fit", fit_score}};
  if (o.robot != nullptr) {
    Expected<GraspScore> gs =
        ScorePartsGraspDocument(scene.truth, scene.table, grasp_doc, o.grasp_score, scene_name, &grasp_samples);
    line["grasp"] = gs.ok() ? gs->ToJson() : nlohmann::json({{"best", -1}, {"passed", false}, {"error", gs.status().message()}});
  }
  st.score_ms = lap();
  line["cpu_ms"] = st.ToJson();
  line["cpu_ms"].erase("wall_ms");
  ev->times.fit_ms += st.fit_ms - single_fit_ms;
  ev->times.grasp_ms += st.grasp_ms - (models.size() == 1 ? single_grasp_ms : 0.0);
  ev->times.score_ms += st.score_ms;
  if (o.robot != nullptr) ev->grasp_docs.push_back(grasp_doc);
  return line;
}

}  // namespace

Expected<SceneEvaluation> EvaluateScene(const ShapeSpec& shape, const std::string& scene_name,
                                        const ScenePipelineOptions& o) {
  if (o.solvers.empty()) return InvalidArgument("the pipeline needs at least one solver");
  SQ_RETURN_IF_ERROR(ValidateFitScoreOptions(o.fit_score));
  const auto wall0 = std::chrono::steady_clock::now();
  SceneEvaluation ev;
  CpuLap lap;

  Expected<Scene> scene = MakeScene(shape, o.scene);
  if (scene.ok() && o.robot != nullptr) ev.truth = scene->TruthJson();
  if (!scene.ok()) return scene.status().WithContext(scene_name);
  ev.times.scene_ms = lap();

  // What the fit sees and the plane it is given: sq-filter's output when the cloud holds the table.
  const PointCloud* object_cloud = &scene->cloud;
  std::optional<Plane> plane = scene->table;
  nlohmann::json filter_json = nullptr;
  std::optional<FilterResult> filtered;
  std::string filter_failure;
  if (o.filter) {
    FilterOptions fo = o.filter_options;
    fo.up = scene->table.normal;
    fo.plane_mode = PlaneMode::kRequired;  // the scene holds a table: as `sq-filter --table`
    Expected<FilterResult> f = FilterScene(scene->cloud, fo);
    if (f.ok()) {
      filtered = std::move(*f);
      object_cloud = &filtered->object;
      plane = filtered->plane;
      filter_json = {{"status", "ok"},
                     {"points_in", scene->cloud.points.size()},
                     {"object_points", filtered->object.points.size()},
                     {"plane", filtered->plane ? nlohmann::json(PlaneToJson(*filtered->plane)["plane"]) : nlohmann::json()},
                     {"clusters", filtered->clusters.size()}};
    } else {
      filter_failure = f.status().message();
      filter_json = {{"status", "failed"}, {"message", filter_failure}};
    }
    ev.times.filter_ms = lap();
  }

  // The true surface is sampled once for every solver's fit and grasp scores.
  const std::vector<Vector3d> truth_samples = scene->truth.SampleSurface(
      std::max(o.fit_score.chamfer_query_samples, o.fit_score.chamfer_reference_samples), o.fit_score.seed);
  const std::vector<Vector3d> grasp_samples(
      truth_samples.begin(), truth_samples.begin() + std::min(truth_samples.size(), o.grasp_score.surface_samples));
  const double shared_score_ms = lap();
  ev.times.score_ms = shared_score_ms;

  for (std::size_t k = 0; k < o.solvers.size(); ++k) {
    StageTimes st;
    FitOptions fit_options = o.fit;
    fit_options.solve.solver = o.solvers[k];
    fit_options.support.plane = o.fit_above_table ? plane : std::nullopt;
    if (o.fit_viewpoint) fit_options.coverage.viewpoint = scene->camera.position();
    Expected<FitResult> fit = filter_failure.empty()
                                  ? FitSuperquadric(*object_cloud, fit_options)
                                  : Expected<FitResult>(Infeasible("sq-filter: " + filter_failure));
    st.fit_ms = lap();

    nlohmann::json grasp_doc;
    if (o.robot != nullptr) {
      grasp_doc = {{"best", -1}, {"grasps", nlohmann::json::array()}};
      if (fit.ok()) {
        const GraspResult grasps = ComputeGrasps(fit->superquadric, plane, *o.robot, o.hands, o.grasp);
        grasp_doc = GraspResultToJson(grasps, fit->superquadric, plane, Isometry3d::Identity());
      }
      st.grasp_ms = lap();
    }

    nlohmann::json fit_score = {{"status", "failed"}, {"chamfer_m", nullptr}, {"iou", 0.0}};
    if (fit.ok()) {
      fit_score = ScoreFit(scene->truth, fit->superquadric, o.fit_score, &truth_samples).ToJson();
      const nlohmann::json info = fit->ToJson()["fit"];  // a named copy: items() must not outlive it
      for (const auto& [key, value] : info.items()) fit_score[key] = value;
    } else {
      ++ev.failed_fits;
      fit_score["solver"] = FitSolverName(o.solvers[k]);
      fit_score["message"] = fit.status().message();
    }
    nlohmann::json line = {{"scene", scene_name},
                           {"object", shape.name},
                           {"solver", FitSolverName(o.solvers[k])},
                           {"fit", fit_score}};
    if (o.robot != nullptr) {
      Expected<GraspScore> gs = ScorePartsGraspDocument(scene->truth, scene->table, grasp_doc, o.grasp_score, scene_name, &grasp_samples);
      if (!gs.ok()) return gs.status();
      line["grasp"] = gs->ToJson();
    }
    if (o.filter) line["filter"] = filter_json;
    st.score_ms = lap();
    if (k == 0) {
      st.scene_ms = ev.times.scene_ms;
      st.filter_ms = ev.times.filter_ms;
      st.score_ms += shared_score_ms;  // the truth samples, shared by the solvers
    }
    line["cpu_ms"] = st.ToJson();
    line["cpu_ms"].erase("wall_ms");
    ev.times.fit_ms += st.fit_ms;
    ev.times.grasp_ms += st.grasp_ms;
    ev.times.score_ms += st.score_ms - (k == 0 ? shared_score_ms : 0.0);
    ev.lines.push_back(std::move(line));
    if (o.robot != nullptr) ev.grasp_docs.push_back(grasp_doc);
    if (o.parts) {
      lap();
      ev.lines.push_back(PartsLine(*scene, shape.name, scene_name, object_cloud, plane, fit, fit_options, st.fit_ms,
                                   grasp_doc, st.grasp_ms, o, truth_samples, grasp_samples, &ev));
    }
  }
  ev.times.wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall0).count();
  return ev;
}

}  // namespace sq
