// sq-eval batch: many scenes end to end in one program (sq/pipeline/scene_pipeline.h: scene -> filter ->
// fit with each solver -> grasps of both hands -> scores), one JSON line per scene and solver,
// streamed to the output in scene order so that memory stays flat. The Makefile runs one process
// per step, which costs each step the program's start-up (about 0.1 s of CPU); for thousands of
// scenes this subcommand is the fast path, and --first/--count split the same batch across
// machines.
//
// --workers N forks N worker processes after start-up (each scene is independent): worker k runs
// scenes first + k, first + k + N, ... and writes its lines to a pipe; the parent reads the pipes in
// turn, so the output is the same bytes whatever N. Processes rather than threads: Ipopt's MUMPS and
// PCL keep global state that is not documented as thread-safe, and a fork costs nothing here.
#include "batch.h"

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#include "cli.h"
#include "sq/pipeline/scene_pipeline.h"
#include "sq/io/file_io.h"
#include "sq/io/json_io.h"
#include "sq/io/mesh_io.h"

namespace sq::cli {
namespace {

struct BatchPlan {
  std::size_t first = 0, count = 0;
  std::string objects;
  std::vector<ShapeSpec> meshes;  // --objects mesh
  ScenePipelineOptions pipeline;
  bool simulate = false;          // --simulate: each line's grasps judged by sq-eval-sim
  std::string robot_path;
};

ShapeSpec ShapeFor(const BatchPlan& plan, std::size_t i) {
  static const std::vector<ShapeSpec> paper = PaperObjects();
  if (plan.objects == "paper") return paper[i % paper.size()];
  if (plan.objects == "mesh") return plan.meshes[i % plan.meshes.size()];
  ShapeSpec shape;
  shape.name = "random";
  shape.superquadric = RandomSuperquadric(i + 1);
  return shape;
}

// `sq-eval-sim simulate` on one line's best grasp (files in a temporary folder): its "simulation"
// block, {"success": false, "outcome": "no_candidate"} when the document has none (exit 4), or
// {"success": false, "outcome": "error", "message"} when the simulation could not run.
nlohmann::json SimulateLine(const BatchPlan& plan, const nlohmann::json& truth, const nlohmann::json& grasp_doc) {
  char dir[] = "/tmp/sq-eval-batch-sim-XXXXXX";
  if (mkdtemp(dir) == nullptr) return {{"success", false}, {"outcome", "error"}, {"message", "mkdtemp failed"}};
  const std::string d = dir;
  nlohmann::json result = {{"success", false}, {"outcome", "error"}, {"message", "sq-eval-sim failed"}};
  if (WriteJsonFile(truth, d + "/truth.json").ok() && WriteJsonFile(grasp_doc, d + "/grasp.json").ok()) {
    const Expected<int> run = RunSibling({"sq-eval-sim", "simulate", "-q", "--truth", d + "/truth.json", "--grasp",
                                          d + "/grasp.json", "--robot", plan.robot_path, "-o", d + "/sim.json"});
    const int code = run.ok() ? *run : -1;
    if (code == kExitOk) {
      auto doc = ReadJsonFile(d + "/sim.json");
      if (doc.ok() && doc->contains("simulation")) result = (*doc)["simulation"];
    } else if (code == kExitSolver) {
      result = {{"success", false}, {"outcome", "no_candidate"}};
    } else {
      result["message"] = "sq-eval-sim exit " + std::to_string(code);
    }
  }
  for (const char* f : {"/truth.json", "/grasp.json", "/sim.json"}) std::remove((d + f).c_str());
  rmdir(dir);
  return result;
}

// Scene i: its seed is i + 1 (as the Makefile's trial k has seed k + 1).
Expected<SceneEvaluation> RunOne(const BatchPlan& plan, std::size_t i) {
  ScenePipelineOptions o = plan.pipeline;
  o.scene.seed = i + 1;
  const ShapeSpec shape = ShapeFor(plan, i);
  auto ev = EvaluateScene(shape, shape.name + "/" + std::to_string(i), o);
  if (!ev.ok() || !plan.simulate) return ev;
  nlohmann::json truth = ev->truth;
  // A mesh is named by the path it was read from: absolute, for the temporary folder.
  if (truth.contains("truth") && truth["truth"].contains("mesh") && truth["truth"]["mesh"].is_string()) {
    char real[4096];
    if (realpath(truth["truth"]["mesh"].get<std::string>().c_str(), real) != nullptr) truth["truth"]["mesh"] = real;
  }
  for (std::size_t k = 0; k < ev->lines.size() && k < ev->grasp_docs.size(); ++k)
    ev->lines[k]["simulation"] = SimulateLine(plan, truth, ev->grasp_docs[k]);
  return ev;
}

std::string Lines(const SceneEvaluation& ev) {
  std::string s;
  for (const auto& line : ev.lines) s += line.dump() + '\n';
  return s;
}

// Summed stage CPU times of the lines read back (the parent does not see the workers' structs).
void AddTimes(const nlohmann::json& line, StageTimes* t) {
  const auto& c = line.value("cpu_ms", nlohmann::json::object());
  t->scene_ms += c.value("scene_cpu_ms", 0.0);
  t->filter_ms += c.value("filter_cpu_ms", 0.0);
  t->fit_ms += c.value("fit_cpu_ms", 0.0);
  t->grasp_ms += c.value("grasp_cpu_ms", 0.0);
  t->score_ms += c.value("score_cpu_ms", 0.0);
}

struct Worker {
  pid_t pid = -1;
  FILE* in = nullptr;
};

// Worker k's loop, in the child: never returns.
[[noreturn]] void WorkerMain(const BatchPlan& plan, std::size_t k, std::size_t workers, int fd) {
  FILE* out = fdopen(fd, "w");
  int code = kExitOk;
  for (std::size_t i = plan.first + k; out != nullptr && i < plan.first + plan.count; i += workers) {
    auto ev = RunOne(plan, i);
    if (!ev.ok()) {
      code = Fail(ev.status());
      break;
    }
    const std::string s = Lines(*ev);
    if (std::fwrite(s.data(), 1, s.size(), out) != s.size() || std::fflush(out) != 0) {
      code = kExitOutput;  // the parent went away
      break;
    }
  }
  if (out != nullptr) std::fclose(out);
  std::fflush(stderr);
  _exit(out == nullptr ? kExitInternal : code);
}

int ExitCodeOf(int wait_status) {
  if (WIFEXITED(wait_status)) return WEXITSTATUS(wait_status);
  return kExitInternal;  // killed by a signal
}

// What the command line sets besides the plan's own fields.
struct BatchFlags {
  std::string solvers = "lm", output = "-", robot_path, meshes;
  std::size_t workers = 1;
  bool no_above_table = false, no_fit_viewpoint = false;
};

// The plan's defaults (set first, so that --help shows them) and every option, bound to `plan` and
// `flags`.
void DeclareBatchOptions(OptionTable& t, BatchPlan& plan, BatchFlags& flags) {
  plan.count = 100;
  plan.objects = "paper";
  ScenePipelineOptions& po = plan.pipeline;
  po.fit_score.chamfer_query_samples = 2000;
  po.fit_score.chamfer_reference_samples = 10000;
  po.fit_score.iou_samples = 5000;
  po.filter_options.voxel_size_m = 0.002;
  t.Size("first", 0, "I", "index of the first scene (its seed is I + 1)", &plan.first);
  t.Size("count", 'n', "N", "number of scenes", &plan.count, 1, 100'000'000);
  t.Choice("objects", 0, "true shapes: the six paper objects in turn, a random superquadric per scene, or the --mesh files",
           {"paper", "random", "mesh"}, &plan.objects);
  t.String("mesh", 0, "FILE[,FILE...]", "meshes (OBJ, STL, PLY; metres, z up) for --objects mesh", &flags.meshes);
  t.String("solvers", 0, "LIST",
           "solvers to fit with, comma-separated, one line per scene and solver in this order: lm (sq-fit's default), "
           "ceres, ipopt; 'both' = ipopt,ceres",
           &flags.solvers);
  t.Double("noise", 0, "M", "Gaussian noise sigma [m]", &po.scene.noise_sigma_m, 0.0, 0.1);
  t.Double("outliers", 0, "F", "outliers as a share of the object points", &po.scene.outlier_fraction, 0.0, 0.99);
  t.Double("table-radius", 0, "M",
           "keep the visible table within this distance of the object in the cloud and run sq-filter's chain on it "
           "(0: object-only clouds, the fit is given the scene's table)",
           &po.scene.table_radius_m, 0.0, 10.0);
  t.Double("voxel", 0, "M", "sq-filter's downsampling voxel [m] (with --table-radius; 0 = off)",
           &po.filter_options.voxel_size_m, 0.0, 1.0);
  t.Flag("no-support", 0, "do not give the fit the table plane (the model may reach through the table)",
         &flags.no_above_table);
  t.Flag("no-fit-viewpoint", 0, "do not give the fit the scene's camera position (as sq-fit --viewpoint none)",
         &flags.no_fit_viewpoint);
  t.Size("chamfer-samples", 0, "N", "surface points queried per Chamfer direction (fewer than 'score': speed)",
         &po.fit_score.chamfer_query_samples, 1, 10'000'000);
  t.Size("reference-samples", 0, "N", "reference surface points of the Chamfer distance",
         &po.fit_score.chamfer_reference_samples, 1, 10'000'000);
  t.Size("iou-samples", 0, "N", "Monte Carlo points for the IoU", &po.fit_score.iou_samples, 1, 100'000'000);
  t.Flag("parts", 0,
         "also fit each scene with sq-fit --parts (a multi-superquadric model per solver), grasp and score it: one "
         "more line per solver, labelled SOLVER+parts",
         &po.parts);
  t.Flag("simulate", 0, "with --robot: also simulate each line's best grasp in MuJoCo (runs sq-eval-sim simulate)",
         &plan.simulate);
  t.String("robot", 0, "FILE", "also compute grasps for both hands with this robot file (e.g. robot/icub.yaml)",
           &flags.robot_path);
  t.Size("workers", 'j', "N", "worker processes (e.g. the number of cores)", &flags.workers, 1, 256);
  t.Output(&flags.output, "JSON lines, '-' for stdout");
}

// The --mesh files, comma-separated, as the shapes of --objects mesh.
Status ReadBatchMeshes(const std::string& meshes, std::vector<ShapeSpec>* shapes) {
  std::istringstream list(meshes);
  for (std::string path; std::getline(list, path, ',');) {
    if (path.empty()) continue;
    auto mesh = ReadMesh(path);
    if (!mesh.ok()) return mesh.status();
    ShapeSpec s;
    s.mesh = std::move(*mesh);
    s.mesh_path = path;
    // The name: the mesh's folder (ycb/<Object>/textured_simple_reoriented.obj) or file stem.
    std::string stem = path.substr(0, path.find_last_of('/'));
    const std::string file = path.substr(path.find_last_of('/') + 1);
    s.name = file.rfind("textured", 0) == 0 && !stem.empty() ? stem.substr(stem.find_last_of('/') + 1)
                                                              : file.substr(0, file.find_last_of('.'));
    shapes->push_back(std::move(s));
  }
  if (shapes->empty()) return InvalidArgument("--objects mesh needs --mesh FILE[,FILE...]");
  return Status::Ok();
}

// --solvers: a comma-separated list of solver names, each at most once, or "both" (ipopt,ceres,
// the order of the results documents' runs).
Expected<std::vector<FitSolver>> ParseBatchSolvers(const std::string& list) {
  if (list == "both") return std::vector<FitSolver>{FitSolver::kIpopt, FitSolver::kCeres};
  std::vector<FitSolver> solvers;
  std::istringstream in(list);
  for (std::string name; std::getline(in, name, ',');) {
    auto solver = ParseFitSolver(name);
    if (!solver.ok()) return InvalidArgument("--solvers: " + solver.status().message());
    if (std::find(solvers.begin(), solvers.end(), *solver) != solvers.end())
      return InvalidArgument("--solvers: '" + name + "' given twice");
    solvers.push_back(*solver);
  }
  if (solvers.empty() || list.back() == ',')
    return InvalidArgument("--solvers: expected a comma-separated list of lm, ceres, ipopt (or 'both')");
  return solvers;
}

// The flags applied to the plan and the pipeline's options validated.
Status ApplyBatchFlags(const BatchFlags& flags, BatchPlan* plan) {
  ScenePipelineOptions& po = plan->pipeline;
  if (flags.no_fit_viewpoint) po.fit_viewpoint = false;
  po.fit_above_table = !flags.no_above_table;
  po.filter = po.scene.table_radius_m > 0.0;
  auto solvers = ParseBatchSolvers(flags.solvers);
  if (!solvers.ok()) return solvers.status();
  po.solvers = std::move(*solvers);
  if (Status s = ValidateSceneOptions(po.scene); !s.ok()) return s;
  if (po.filter)
    if (Status s = ValidateFilterOptions(po.filter_options); !s.ok()) return s;
  if (plan->objects == "mesh") return ReadBatchMeshes(flags.meshes, &plan->meshes);
  if (!flags.meshes.empty()) return InvalidArgument("--mesh needs --objects mesh");
  return Status::Ok();
}

// The output: streamed to a temporary file renamed at the end (no partial output), or straight to
// stdout.
class BatchOutput {
 public:
  explicit BatchOutput(const std::string& output) : output_(output), tmp_(output == "-" ? "" : output + ".part") {}

  Status Open() {
    if (!tmp_.empty()) {
      file_.open(tmp_, std::ios::binary | std::ios::trunc);
      if (!file_) return IoError(output_ + ": cannot write");
    }
    return Status::Ok();
  }
  std::ostream& stream() { return tmp_.empty() ? std::cout : file_; }
  // The temporary file removed; returns `code`.
  int Abandon(int code) {
    if (!tmp_.empty()) {
      file_.close();
      std::remove(tmp_.c_str());
    }
    return code;
  }
  // Flushed and, for a file, renamed into place; kExitOk or the exit code of the failure.
  int Finish() {
    std::ostream& out = stream();
    out.flush();
    if (!out) return Abandon(Fail(IoError(DisplayName(output_) + ": write failed")));
    if (!tmp_.empty()) {
      file_.close();
      if (std::rename(tmp_.c_str(), output_.c_str()) != 0) return Fail(IoError(output_ + ": cannot rename " + tmp_));
    }
    return kExitOk;
  }

 private:
  std::string output_, tmp_;
  std::ofstream file_;
};

// With more than one worker: forks them, worker k running scenes first + k, first + k + workers, ...
// into its pipe (WorkerMain); with one, leaves the pool empty.
Status StartWorkers(const BatchPlan& plan, std::size_t workers, std::vector<Worker>* pool) {
  if (workers <= 1) return Status::Ok();
  std::cout.flush();
  std::cerr.flush();
  for (std::size_t k = 0; k < workers; ++k) {
    int fds[2];
    if (pipe(fds) != 0) return Internal("pipe failed");
    const pid_t pid = fork();
    if (pid < 0) return Internal("fork failed");
    if (pid == 0) {
      close(fds[0]);
      for (const Worker& w : *pool) std::fclose(w.in);  // the earlier workers' pipes
      WorkerMain(plan, k, workers, fds[1]);
    }
    close(fds[1]);
    pool->push_back({pid, fdopen(fds[0], "r")});
  }
  return Status::Ok();
}

// Worker `w` stopped early (it has printed why): every other worker stopped, all reaped, the pool
// emptied; returns the exit code to end with (the worker's).
int EndOnEarlyWorker(Worker& w, std::vector<Worker>& pool) {
  int status = 0;
  waitpid(w.pid, &status, 0);
  w.pid = -1;
  const int code = ExitCodeOf(status);
  for (Worker& other : pool)
    if (other.pid > 0) kill(other.pid, SIGTERM);
  for (Worker& other : pool) {
    std::fclose(other.in);
    if (other.pid > 0) waitpid(other.pid, nullptr, 0);
  }
  pool.clear();
  return code == kExitOk ? Fail(Internal("a worker ended early")) : code;
}

// Every scene in order: its lines computed here (no workers) or read from its worker's pipe,
// written to `out`, their stage times added to `total` and their failed fits to `failures`.
// kExitOk, or the exit code to end with.
int StreamScenes(const BatchPlan& plan, std::size_t lines_per_scene, std::vector<Worker>& pool, std::ostream& out,
                 StageTimes* total, std::size_t* failures) {
  char* buf = nullptr;
  std::size_t cap = 0;
  for (std::size_t i = plan.first; i < plan.first + plan.count; ++i) {
    std::string block;
    if (pool.empty()) {
      auto ev = RunOne(plan, i);
      if (!ev.ok()) return Fail(ev.status());
      block = Lines(*ev);
    } else {
      Worker& w = pool[(i - plan.first) % pool.size()];
      for (std::size_t l = 0; l < lines_per_scene; ++l) {
        const ssize_t n = getline(&buf, &cap, w.in);
        if (n <= 0) {
          const int code = EndOnEarlyWorker(w, pool);
          std::free(buf);
          return code;
        }
        block.append(buf, static_cast<std::size_t>(n));
      }
    }
    std::istringstream lines(block);
    for (std::string line; std::getline(lines, line);) {
      const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
      AddTimes(j, total);
      if (j.is_object() && j.contains("fit") && j["fit"].value("status", "") == "failed") ++*failures;
    }
    out << block;
    if (Verbosity() >= 1 && (i - plan.first + 1) % 100 == 0)
      Info(std::to_string(i - plan.first + 1) + "/" + std::to_string(plan.count) + " scenes");
  }
  std::free(buf);
  return kExitOk;
}

// Waits for every worker and empties the pool; the last non-zero exit code, or kExitOk.
int ReapWorkers(std::vector<Worker>& pool) {
  int worst = kExitOk;
  for (Worker& w : pool) {
    std::fclose(w.in);
    int status = 0;
    waitpid(w.pid, &status, 0);
    if (ExitCodeOf(status) != kExitOk) worst = ExitCodeOf(status);
  }
  pool.clear();
  return worst;
}

// The one-line summary: wall and CPU time (this process and its workers), failed fits, CPU per
// scene and stage, peak memory.
void ReportBatch(const BatchPlan& plan, std::size_t lines_per_scene, std::size_t workers, double total_s,
                 std::size_t failures, const StageTimes& total) {
  rusage self{}, children{};
  getrusage(RUSAGE_SELF, &self);
  getrusage(RUSAGE_CHILDREN, &children);
  auto cpu_s = [](const rusage& r) {
    return r.ru_utime.tv_sec + r.ru_stime.tv_sec + 1e-6 * (r.ru_utime.tv_usec + r.ru_stime.tv_usec);
  };
  char summary[512];
  const double n = static_cast<double>(plan.count);
  std::snprintf(summary, sizeof summary,
                "%zu scenes x %zu solvers, %zu worker(s): %.1f s wall, %.1f s CPU (%zu failed fits); CPU per scene "
                "[ms]: scene %.1f, filter %.1f, fit %.1f, grasp %.1f, score %.1f; peak RSS %.0f MB (parent), %.0f MB "
                "(largest worker)",
                plan.count, lines_per_scene, workers, total_s, cpu_s(self) + cpu_s(children), failures,
                total.scene_ms / n, total.filter_ms / n, total.fit_ms / n, total.grasp_ms / n, total.score_ms / n,
                self.ru_maxrss / 1024.0, children.ru_maxrss / 1024.0);
  Info(summary);
}

}  // namespace

int RunBatch(int argc, char** argv) {
  OptionTable t({"sq-eval batch", "[options] -o SCORES.jsonl",
                 "Runs scenes end to end in one program: scene i (seed i + 1) -> with --table-radius, sq-filter's chain "
                 "(table plane and object cluster) -> sq-fit with each solver, above the table -> with --robot, the "
                 "grasps of both hands -> the scores of 'sq-eval score' against the truth. One JSON line per scene "
                 "and solver (the score document plus \"filter\" and per-stage CPU times \"cpu_ms\"), in scene "
                 "order, readable by 'sq-eval aggregate'. --objects paper cycles through the six paper objects, "
                 "random draws a random superquadric per scene, mesh cycles through the --mesh files. "
                 "--workers N runs N worker processes; the output is the same bytes for any N.",
                 "sq-eval batch --count 1000 --objects random --robot robot/icub.yaml --workers 2 -o scores.jsonl\n"
                 "sq-eval batch --first 500 --count 500 -o part2.jsonl   # the second half, e.g. on another machine"});
  BatchPlan plan;
  BatchFlags flags;
  DeclareBatchOptions(t, plan, flags);
  auto parsed = t.Parse(argc, argv, 0);
  if (parsed.exit_now) return parsed.exit_code;
  if (Status s = ApplyBatchFlags(flags, &plan); !s.ok()) return Fail(s);
  std::optional<RobotDescription> robot;
  if (!flags.robot_path.empty()) {
    auto r = ReadRobotFile(flags.robot_path);
    if (!r.ok()) return Fail(r.status());
    robot = std::move(*r);
    plan.pipeline.robot = &*robot;
    plan.robot_path = flags.robot_path;
  }
  if (plan.simulate && !robot) return Fail(InvalidArgument("--simulate needs --robot"));
  const std::size_t workers = std::min(flags.workers, plan.count);

  BatchOutput output(flags.output);
  if (Status s = output.Open(); !s.ok()) return Fail(s);
  const auto start = std::chrono::steady_clock::now();
  std::size_t failures = 0;
  StageTimes total;
  std::vector<Worker> pool;
  if (Status s = StartWorkers(plan, workers, &pool); !s.ok()) return output.Abandon(Fail(s));
  const std::size_t lines_per_scene = plan.pipeline.solvers.size() * (plan.pipeline.parts ? 2 : 1);
  if (int code = StreamScenes(plan, lines_per_scene, pool, output.stream(), &total, &failures); code != kExitOk)
    return output.Abandon(code);
  if (int worst = ReapWorkers(pool); worst != kExitOk) return output.Abandon(worst);
  if (int code = output.Finish(); code != kExitOk) return code;
  const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ReportBatch(plan, lines_per_scene, workers, total_s, failures, total);
  return kExitOk;
}

}  // namespace sq::cli
