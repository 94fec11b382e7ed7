// sq-eval batch: many scenes end to end in one process (scene -> fit with each solver -> score),
// one JSON line per scene and solver, streamed to the output so that memory stays flat. The
// Makefile runs one process per step, which costs each step the program's start-up (loading PCL,
// OpenCV, Ceres, Ipopt: about 0.1-0.3 s); for thousands of scenes this subcommand is the fast
// path, and --first/--count split the same batch across machines.
#include "batch.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>

#include "cli.h"
#include "sq/file_io.h"
#include "sq/json_io.h"
#include "sq/scene.h"
#include "sq/score.h"

#include "sq/fit.h"
#include "sq/grasp.h"
#include "sq/robot.h"

namespace sq::cli {

int RunBatch(int argc, char** argv) {
  OptionTable t({"sq-eval batch", "[options] -o SCORES.jsonl",
                 "Runs scenes end to end in one process: scene i (seed first + i) -> sq's fit with each solver -> the "
                 "fit score, and with --robot the grasps of both hands and their scores; one JSON line per scene and solver (the score document of 'sq-eval score', plus step "
                 "times), readable by 'sq-eval aggregate'. --objects paper cycles through the six paper objects, "
                 "random draws a random superquadric per scene.",
                 "sq-eval batch --count 1000 --objects random -o scores.jsonl\n"
                 "sq-eval batch --first 500 --count 500 -o part2.jsonl   # the second half, e.g. on another machine"});
  std::size_t first = 0, count = 100;
  std::string objects = "paper", solvers = "ipopt", output = "-";
  SceneOptions so;
  FitScoreOptions fo;
  fo.chamfer_query_samples = 2000;
  fo.chamfer_reference_samples = 10000;
  fo.iou_samples = 5000;
  t.Size("first", 0, "I", "index of the first scene (its seed is I + 1)", &first);
  t.Size("count", 'n', "N", "number of scenes", &count, 1, 100'000'000);
  t.Choice("objects", 0, "true shapes: the six paper objects in turn, or a random superquadric per scene",
           {"paper", "random"}, &objects);
  t.Choice("solvers", 0, "fit with ipopt, ceres or both", {"ipopt", "ceres", "both"}, &solvers);
  t.Double("noise", 0, "M", "Gaussian noise sigma [m]", &so.noise_sigma_m, 0.0, 0.1);
  t.Double("outliers", 0, "F", "outliers as a share of the object points", &so.outlier_fraction, 0.0, 0.99);
  t.Size("chamfer-samples", 0, "N", "surface points queried per Chamfer direction (fewer than 'score': speed)",
         &fo.chamfer_query_samples, 1, 10'000'000);
  t.Size("reference-samples", 0, "N", "reference surface points of the Chamfer distance", &fo.chamfer_reference_samples,
         1, 10'000'000);
  t.Size("iou-samples", 0, "N", "Monte Carlo points for the IoU", &fo.iou_samples, 1, 100'000'000);
  std::string robot_path;
  t.String("robot", 0, "FILE", "also compute grasps for both hands with this robot file (e.g. robot/icub.yaml)",
           &robot_path);
  t.Output(&output, "JSON lines, '-' for stdout");
  auto parsed = t.Parse(argc, argv, 0);
  if (parsed.exit_now) return parsed.exit_code;
  std::optional<RobotDescription> robot;
  if (!robot_path.empty()) {
    auto r = ReadRobotFile(robot_path);
    if (!r.ok()) return Fail(r.status());
    robot = std::move(*r);
  }
  const GraspScoreOptions grasp_score_options;
  std::vector<FitSolver> solver_list;
  if (solvers != "ceres") solver_list.push_back(FitSolver::kIpopt);
  if (solvers != "ipopt") solver_list.push_back(FitSolver::kCeres);
  // Streamed to a temporary file renamed at the end (no partial output), or straight to stdout.
  const std::string tmp = output == "-" ? "" : output + ".part";
  std::ofstream file;
  if (!tmp.empty()) {
    file.open(tmp, std::ios::binary | std::ios::trunc);
    if (!file) return Fail(IoError(output + ": cannot write"));
  }
  std::ostream& out = tmp.empty() ? std::cout : file;
  const auto paper = PaperObjects();
  const auto start = std::chrono::steady_clock::now();
  std::size_t failures = 0;
  for (std::size_t i = first; i < first + count; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    ShapeSpec shape;
    if (objects == "paper") {
      shape = paper[i % paper.size()];
    } else {
      shape.name = "random";
      shape.superquadric = RandomSuperquadric(i + 1);
    }
    so.seed = i + 1;
    auto scene = MakeScene(shape, so);
    if (!scene.ok()) return Fail(scene.status().WithContext("scene " + std::to_string(i)));
    const double scene_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    for (FitSolver solver : solver_list) {
      FitOptions fit_options;
      fit_options.solver = solver;
      auto fit = FitSuperquadric(scene->cloud, fit_options);
      nlohmann::json fit_score = {{"status", "failed"}, {"chamfer_m", nullptr}, {"iou", 0.0}};
      const auto t1 = std::chrono::steady_clock::now();
      if (fit.ok()) {
        fit_score = ScoreFit(scene->truth, fit->superquadric, fo).ToJson();
        const nlohmann::json info = fit->ToJson()["fit"];
        for (const auto& [key, value] : info.items()) fit_score[key] = value;
      } else {
        ++failures;
        fit_score["message"] = fit.status().message();
      }
      double score_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count();
      nlohmann::json line = {{"scene", shape.name + "/" + std::to_string(i)},
                             {"object", shape.name},
                             {"solver", FitSolverName(solver)},
                             {"fit", fit_score}};
      if (robot) {
        // Both hands on the fitted model, the scene's table; scored against the truth.
        nlohmann::json grasp_doc = {{"best", -1}, {"grasps", nlohmann::json::array()}};
        if (fit.ok()) {
          const GraspResult grasps =
              ComputeGrasps(fit->superquadric, scene->table, *robot, {"right", "left"}, GraspOptions{});
          grasp_doc = GraspResultToJson(grasps, fit->superquadric, scene->table, Isometry3d::Identity());
        }
        const auto t2 = std::chrono::steady_clock::now();
        auto grasp_score = ScoreGraspDocument(scene->truth, scene->table, grasp_doc, grasp_score_options, "grasp");
        if (!grasp_score.ok()) return Fail(grasp_score.status().WithContext("scene " + std::to_string(i)));
        line["grasp"] = grasp_score->ToJson();
        score_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t2).count();
      }
      line["scene_ms"] = scene_ms;
      line["score_ms"] = score_ms;
      out << line.dump() << '\n';
    }
    if (Verbosity() >= 1 && (i - first + 1) % 100 == 0)
      Info(std::to_string(i - first + 1) + "/" + std::to_string(count) + " scenes");
  }
  out.flush();
  if (!out) return Fail(IoError(DisplayName(output) + ": write failed"));
  if (!tmp.empty()) {
    file.close();
    if (std::rename(tmp.c_str(), output.c_str()) != 0) return Fail(IoError(output + ": cannot rename " + tmp));
  }
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  Info(std::to_string(count) + " scenes x " + std::to_string(solver_list.size()) + " solvers in " +
       std::to_string(total_s) + " s (" + std::to_string(failures) + " failed fits)");
  return kExitOk;
}

}  // namespace sq::cli
