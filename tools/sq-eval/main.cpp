// sq-eval: benchmark scenes with known truth, scores of fits and grasps against that truth, their
// aggregation into tables and plots, and pictures. One subcommand per job; the logic is in the
// library (scene.h, score.h, aggregate.h, plot.h, render.h).
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <map>
#include <sstream>

#include "batch.h"
#include "cli.h"
#include "tool_io.h"
#include "sq/aggregate.h"
#include "sq/cloud_io.h"
#include "sq/file_io.h"
#include "sq/json_io.h"
#include "sq/mesh_io.h"
#include "sq/parts_model.h"
#include "sq/plot.h"
#include "sq/render.h"
#include "sq/scene.h"
#include "sq/score.h"

namespace {

using namespace sq;
using namespace sq::cli;

const char* kSubcommands =
    "Subcommands:\n"
    "  scene      make a benchmark scene: a true shape on a table seen by a virtual camera\n"
    "  score      score a fit (and a grasp) against a scene's truth\n"
    "  aggregate  many score files -> CSV, Markdown report, PNG plots\n"
    "  render     PNG picture of a cloud, its fitted superquadric and the hand poses\n"
    "  batch      many scenes end to end in one process (scene, fit, score) -> JSON lines\n"
    "Run 'sq-eval SUBCOMMAND --help' for its options.\n";

int RunScene(int argc, char** argv) {
  OptionTable t({"sq-eval scene", "[options] -o CLOUD --truth TRUTH.json [--table TABLE.json]",
                 "Makes a benchmark scene in the iCub root frame (z up, x backwards): a true shape (a superquadric "
                 "or a mesh) standing on the table z = -0.19 m about 0.3 m in front of the robot, with a random yaw "
                 "and position jitter, seen by a 320x240 pinhole camera near the eyes through exact ray casting, plus "
                 "noise and outliers. Writes the cloud, the truth file and the table plane.",
                 "sq-eval scene --superquadric 0.035,0.035,0.1,0.1,1 --name bottle --seed 3 -o c.pcd --truth t.json\n"
                 "sq-eval scene --mesh ycb/YcbMustardBottle/textured_simple_reoriented.obj -o c.pcd --truth t.json"});
  std::vector<double> superquadric, position, camera;
  std::string mesh_path, name = "object", truth_path, table_path, output = "-";
  bool random_shape = false;
  SceneOptions o;
  std::uint64_t seed = 1;
  t.Doubles("superquadric", 0, "A1,A2,A3,E1,E2", "true shape: a superquadric (semi-axes [m], exponents)", 5, &superquadric);
  t.String("mesh", 0, "FILE", "true shape: a mesh (OBJ, STL or PLY, metres, z up)", &mesh_path);
  std::string object;
  t.String("object", 0, "NAME", "true shape: one of the six paper objects (bottle, cereal_box, ball, mug, sponge, toy_car)",
           &object);
  t.Flag("random-superquadric", 0, "true shape: a random superquadric drawn from --seed (sizes 2-8 cm, e 0.1-1.5)",
         &random_shape);
  t.String("name", 0, "NAME", "object name recorded in the truth file", &name);
  t.Doubles("position", 0, "X,Y,Z", "nominal object position [m, root]; default -0.3,0,-0.19", 3, &position);
  t.Double("jitter", 0, "M", "object position jitter on the table, +- [m]", &o.position_jitter_m, 0.0, 1.0);
  t.Doubles("camera", 0, "X,Y,Z", "nominal camera position [m, root]; default -0.05,0,0.33", 3, &camera);
  t.Double("noise", 0, "M", "Gaussian noise sigma [m]", &o.noise_sigma_m, 0.0, 0.1);
  t.Double("outliers", 0, "F", "outliers as a share of the object points, [0, 1)", &o.outlier_fraction, 0.0, 0.99);
  t.Double("table-radius", 0, "M", "also keep the table's points within this distance of the object [m] (0: none)",
           &o.table_radius_m, 0.0, 10.0);
  t.Size("max-points", 0, "N", "at most N object points (random subset; 0 = every hit pixel)", &o.max_points);
  t.String("truth", 0, "FILE", "write the truth file here (required)", &truth_path);
  t.String("table", 0, "FILE", "write the table plane JSON here", &table_path);
  t.Output(&output, "the cloud (format from the extension; '-' = PCD on stdout)");
  t.Seed(&seed);
  auto parsed = t.Parse(argc, argv, 0);
  if (parsed.exit_now) return parsed.exit_code;
  const int shapes = !superquadric.empty() + !mesh_path.empty() + random_shape + !object.empty();
  if (shapes != 1)
    return Fail(InvalidArgument("give exactly one of --superquadric, --mesh, --object, --random-superquadric"));
  if (truth_path.empty()) return Fail(InvalidArgument("--truth FILE is required"));
  o.seed = seed;
  if (!position.empty()) o.object_position = Vector3d(position[0], position[1], position[2]);
  if (!camera.empty()) o.camera_position = Vector3d(camera[0], camera[1], camera[2]);
  ShapeSpec shape;
  shape.name = name;
  if (!object.empty()) {
    auto paper = PaperObject(object);
    if (!paper.ok()) return Fail(paper.status());
    shape = *paper;
    if (name != "object") shape.name = name;
  } else if (!mesh_path.empty()) {
    auto mesh = ReadMesh(mesh_path);
    if (!mesh.ok()) return Fail(mesh.status());
    shape.mesh = std::move(*mesh);
    shape.mesh_path = mesh_path;
  } else {
    Superquadric sq = random_shape ? RandomSuperquadric(seed) : Superquadric{};
    if (!random_shape) {
      sq.size = Vector3d(superquadric[0], superquadric[1], superquadric[2]);
      sq.epsilon = Eigen::Vector2d(superquadric[3], superquadric[4]);
    }
    if (Status s = ValidateSuperquadric(sq); !s.ok()) return Fail(InvalidArgument("--superquadric: " + s.message()));
    shape.superquadric = sq;
  }
  auto scene = MakeScene(shape, o);
  if (!scene.ok()) return Fail(scene.status());
  Info(shape.name + ": " + std::to_string(scene->object_points) + " object points (" + std::to_string(scene->visible_pixels) +
       " pixels), " + std::to_string(scene->table_points) + " table, " + std::to_string(scene->outliers) + " outliers");
  if (Status s = WriteJsonFile(scene->TruthJson(), truth_path); !s.ok()) return Fail(s);
  if (!table_path.empty())
    if (Status s = WriteJsonFile(PlaneToJson(scene->table), table_path); !s.ok()) return Fail(s);
  if (Status s = WriteCloud(scene->cloud, output); !s.ok()) return Fail(s);
  return kExitOk;
}

int RunScore(int argc, char** argv) {
  OptionTable t({"sq-eval score", "--truth TRUTH.json --fit FIT.json [--grasp GRASP.json] [-o SCORE.json]",
                 "Scores an sq-fit result against the true shape (symmetric Chamfer distance of the full surfaces, "
                 "volume IoU, size and centre errors in a canonical form) and, with --grasp, every candidate of an "
                 "sq-grasp result (table clearance of the palm-side half of the hand ellipsoid, palm outside the "
                 "object, hand centre within 2 cm of the centroid across the palm, width against the aperture, "
                 "feasibility, reachability). Grasp checks are geometric proxies, not a robot's success rate.",
                 "sq-eval score --truth t.json --fit fit.json --grasp grasp.json --scene bottle/03 -o score.json"});
  std::string truth_path, fit_path, grasp_path, scene_name, output = "-";
  FitScoreOptions fo;
  GraspScoreOptions go;
  bool no_reach = false;
  t.String("truth", 0, "FILE", "truth file from 'sq-eval scene' (required)", &truth_path);
  t.String("fit", 0, "FILE", "sq-fit result (required)", &fit_path);
  t.String("grasp", 0, "FILE", "sq-grasp result", &grasp_path);
  t.String("scene", 0, "NAME", "scene name recorded in the score (default: the truth file's path)", &scene_name);
  t.Size("chamfer-samples", 0, "N", "surface points queried per direction for the Chamfer distance",
         &fo.chamfer_query_samples, 1, 10'000'000);
  t.Size("reference-samples", 0, "N", "surface points of the reference side of the Chamfer distance",
         &fo.chamfer_reference_samples, 1, 10'000'000);
  t.Size("iou-samples", 0, "N", "Monte Carlo points for the volume IoU", &fo.iou_samples, 1, 100'000'000);
  t.Double("aperture", 0, "M", "hand aperture [m] the object's width along the palm normal must fit (iCub: assumed)",
           &go.aperture_m, 0.0, 1.0);
  t.Double("max-offset", 0, "M", "largest hand-centre offset from the centroid across the palm [m]", &go.max_offset_m,
           0.0, 1.0);
  t.Double("min-clearance", 0, "M", "least height of the palm-side half of the hand ellipsoid over the table [m]",
           &go.min_table_clearance_m, -1.0, 1.0);
  t.Flag("no-reachability", 0, "do not fail candidates whose reachability is not reported", &no_reach);
  t.Output(&output);
  auto parsed = t.Parse(argc, argv, 0);
  if (parsed.exit_now) return parsed.exit_code;
  if (truth_path.empty() || fit_path.empty()) return Fail(InvalidArgument("--truth and --fit are required"));
  go.require_reachability = !no_reach;
  auto truth = ReadSceneTruth(truth_path);
  if (!truth.ok()) return Fail(truth.status());
  auto fit_doc = ReadJsonFile(fit_path);
  if (!fit_doc.ok()) return Fail(fit_doc.status());
  const std::string fit_name = DisplayName(fit_path);
  if (!fit_doc->is_object() || (!fit_doc->contains("superquadric") && !fit_doc->contains("fit")))
    return Fail(InvalidInput(fit_name + ": superquadric: missing (not an sq-fit result?)"));
  const nlohmann::json fit_info = fit_doc->value("fit", nlohmann::json::object());
  // A document with a "fit" block but no model records a failed fit (the batch keeps going).
  nlohmann::json fit_score = {{"status", "failed"}, {"chamfer_m", nullptr}, {"iou", 0.0}};
  // A multi-part model (sq-fit --parts) is scored as the union of its parts, and labelled
  // "SOLVER+parts" so that tables keep it apart from the single fit.
  const bool has_parts = fit_doc->contains("parts");
  std::size_t part_count = 0;
  if (fit_doc->contains("superquadric")) {
    auto fit = SuperquadricFromJson((*fit_doc)["superquadric"], fit_name + ": superquadric");
    if (!fit.ok()) return Fail(fit.status());
    if (has_parts) {
      auto parts = ModelPartsFromJson(*fit_doc, fit_name);
      if (!parts.ok()) return Fail(parts.status());
      part_count = parts->size();
      fit_score = ScoreFitParts(truth->truth, *parts, fo).ToJson();
    } else {
      fit_score = ScoreFit(truth->truth, *fit, fo).ToJson();
    }
  }
  for (const char* key : {"solver", "status", "cost", "iterations", "time_ms", "points_in", "points_used"})
    if (fit_info.contains(key)) fit_score[key] = fit_info[key];
  std::string solver = fit_info.contains("solver") && fit_info["solver"].is_string()
                           ? fit_info["solver"].get<std::string>() : std::string("?");
  if (has_parts) {
    solver += "+parts";
    fit_score["parts"] = part_count;
    // The whole multi-part fit's time (the single fit, then the parts).
    if (fit_info.contains("parts") && fit_info["parts"].is_object() && fit_info["parts"].contains("time_ms") &&
        fit_info.contains("time_ms") && fit_info["time_ms"].is_number() && fit_info["parts"]["time_ms"].is_number())
      fit_score["time_ms"] = fit_info["time_ms"].get<double>() + fit_info["parts"]["time_ms"].get<double>();
  }
  nlohmann::json score = {{"scene", scene_name.empty() ? truth_path : scene_name},
                          {"object", truth->truth.name()},
                          {"solver", solver},
                          {"fit", fit_score}};
  if (!grasp_path.empty()) {
    auto grasp_doc = ReadJsonFile(grasp_path);
    if (!grasp_doc.ok()) return Fail(grasp_doc.status());
    auto grasp = ScoreGraspDocument(truth->truth, truth->table, *grasp_doc, go, DisplayName(grasp_path));
    if (!grasp.ok()) return Fail(grasp.status());
    score["grasp"] = grasp->ToJson();
  }
  if (Status s = WriteJsonFile(score, output); !s.ok()) return Fail(s);
  return kExitOk;
}

int RunAggregate(int argc, char** argv) {
  OptionTable t({"sq-eval aggregate", "[options] [SCORE.json ...]",
                 "Reads score files (arguments, and/or one path per line from --list), writes one CSV row per file, a "
                 "Markdown report with per-object and per-solver summaries beside the paper's Tables II/III, and "
                 "PNG box plots of the errors and times.",
                 "sq-eval aggregate --list scores.txt --csv results.csv --plots out/ -o report.md"});
  std::string list_path, csv_path, plots_dir, output = "-", title = "sq-eval report", preamble_path;
  t.String("list", 0, "FILE", "file with one score path per line ('-' = stdin)", &list_path);
  t.String("csv", 0, "FILE", "write the CSV table here", &csv_path);
  t.String("plots", 0, "DIR", "write the PNG plots into this (existing) directory", &plots_dir);
  t.String("title", 0, "TEXT", "report title", &title);
  t.String("preamble", 0, "FILE", "Markdown text placed under the title", &preamble_path);
  t.Output(&output, "the Markdown report, '-' for stdout");
  auto parsed = t.Parse(argc, argv, 1'000'000);
  if (parsed.exit_now) return parsed.exit_code;
  std::vector<std::string> paths = parsed.positional;
  if (!list_path.empty()) {
    auto text = ReadFileBytes(list_path);
    if (!text.ok()) return Fail(text.status());
    std::istringstream in(*text);
    for (std::string line; std::getline(in, line);)
      if (!line.empty()) paths.push_back(line);
  }
  if (paths.empty()) return Fail(InvalidArgument("no score files given"));
  std::vector<EvalRow> rows;
  for (const auto& p : paths) {
    // A score file holds one document, a batch file one document per line.
    auto bytes = ReadFileBytes(p);
    if (!bytes.ok()) return Fail(bytes.status());
    std::vector<nlohmann::json> docs;
    auto whole = ParseJson(*bytes, DisplayName(p));
    if (whole.ok()) {
      docs.push_back(std::move(*whole));
    } else {
      std::istringstream in(*bytes);
      std::size_t line_no = 0;
      for (std::string line; std::getline(in, line);) {
        ++line_no;
        if (line.empty()) continue;
        auto doc = ParseJson(line, DisplayName(p) + ":" + std::to_string(line_no));
        if (!doc.ok()) return Fail(doc.status());
        docs.push_back(std::move(*doc));
      }
    }
    for (const auto& doc : docs) {
      auto row = EvalRowFromJson(doc, DisplayName(p));
      if (!row.ok()) return Fail(row.status());
      rows.push_back(std::move(*row));
    }
  }
  const auto groups = Summarise(rows);
  ReportOptions ro;
  ro.title = title;
  if (!preamble_path.empty()) {
    auto text = ReadFileBytes(preamble_path);
    if (!text.ok()) return Fail(text.status());
    ro.preamble = *text;
  }
  if (!csv_path.empty())
    if (Status s = WriteFileAtomically(csv_path, EncodeCsv(rows)); !s.ok()) return Fail(s);
  if (!plots_dir.empty()) {
    struct Plot {
      const char* file;
      BoxPlotOptions options;
      double (*value)(const EvalRow&);
    };
    const Plot plots[] = {
        {"chamfer.png", {"Fit: symmetric Chamfer distance to the true shape", "Chamfer [mm]", true},
         [](const EvalRow& r) { return r.chamfer_m * 1e3; }},
        {"iou.png", {"Fit: volume IoU with the true shape", "IoU", false}, [](const EvalRow& r) { return r.iou; }},
        {"fit_time.png", {"Fit time per scene", "time [ms]", true}, [](const EvalRow& r) { return r.fit_time_ms; }},
        {"grasp_time.png", {"Grasp time per hand (chosen candidate)", "time [ms]", true},
         [](const EvalRow& r) { return r.has_grasp ? r.grasp_time_ms : NAN; }},
        {"grasp_offset.png", {"Grasp: hand centre offset from the true centroid across the palm", "offset [mm]", false},
         [](const EvalRow& r) { return r.has_grasp ? r.offset_m * 1e3 : NAN; }},
    };
    std::map<std::pair<std::string, std::string>, std::vector<const EvalRow*>> by_group;
    for (const auto& r : rows) by_group[{r.object, r.solver}].push_back(&r);
    for (const auto& plot : plots) {
      std::vector<PlotSeries> series;
      for (const auto& [key, members] : by_group) {
        PlotSeries s{key.first + " / " + key.second, {}};
        for (const EvalRow* r : members) s.values.push_back(plot.value(*r));
        series.push_back(std::move(s));
      }
      auto png = BoxPlotPng(series, plot.options);
      if (!png.ok()) {
        Detail(std::string(plot.file) + ": " + png.status().message());
        continue;
      }
      if (Status s = WriteFileAtomically(plots_dir + "/" + plot.file, *png); !s.ok()) return Fail(s);
      ro.images.push_back({plot.file, plot.options.title});
    }
  }
  if (Status s = WriteFileAtomically(output, MarkdownReport(groups, ro)); !s.ok()) return Fail(s);
  Info("aggregated " + std::to_string(rows.size()) + " score files");
  return kExitOk;
}

int RunRender(int argc, char** argv) {
  OptionTable t({"sq-eval render", "--cloud CLOUD [--fit FIT.json] [--grasp GRASP.json] [--truth T.json] -o PNG",
                 "Draws the cloud, the fitted superquadric (orange), each hand candidate's ellipsoid (green: the "
                 "chosen one) with the hand frame's axes (x red, y green, z blue), the table (from --truth) and, "
                 "with --show-truth, the true shape (a grey veil) from a chosen viewpoint, with a z-buffer, into a PNG (the paper's Figs. 9-10).",
                 "sq-eval render --cloud c.pcd --fit fit.json --grasp grasp.json --truth t.json -o view.png"});
  std::string cloud_path, fit_path, grasp_path, truth_path, output;
  std::vector<double> eye, target;
  RenderOptions o;
  bool show_truth = false;
  t.String("cloud", 0, "FILE", "the point cloud", &cloud_path);
  t.String("fit", 0, "FILE", "sq-fit result", &fit_path);
  t.String("grasp", 0, "FILE", "sq-grasp result", &grasp_path);
  t.String("truth", 0, "FILE", "truth file (adds the true shape and the table)", &truth_path);
  t.Doubles("eye", 0, "X,Y,Z", "viewpoint [m]; default 0.45 m from the target, in front, above, to the left", 3, &eye);
  t.Doubles("target", 0, "X,Y,Z", "point looked at [m]; default the middle of the cloud", 3, &target);
  t.Flag("show-truth", 0, "draw the true shape from --truth", &show_truth);
  t.Int("width", 0, "PX", "image width", &o.width_px, 64, 4096);
  t.Int("height", 0, "PX", "image height", &o.height_px, 64, 4096);
  t.Double("focal", 0, "PX", "focal length", &o.focal_px, 1.0, 1e5);
  t.Output(&output, "the PNG file");
  auto parsed = t.Parse(argc, argv, 0);
  if (parsed.exit_now) return parsed.exit_code;
  if (output.empty()) return Fail(InvalidArgument("-o PNG is required"));
  if (!eye.empty()) o.eye = Vector3d(eye[0], eye[1], eye[2]);
  if (!target.empty()) o.target = Vector3d(target[0], target[1], target[2]);
  RenderInput in;
  if (!cloud_path.empty()) {
    auto cloud = LoadCloud(cloud_path);
    if (!cloud.ok()) return Fail(cloud.status());
    in.cloud = std::move(*cloud);
  }
  if (!fit_path.empty()) {
    auto j = ReadJsonFile(fit_path);
    if (!j.ok()) return Fail(j.status());
    // A multi-part model (sq-fit --parts) is drawn part by part.
    auto parts = ModelPartsFromJson(*j, DisplayName(fit_path));
    if (!parts.ok()) return Fail(parts.status());
    if (parts->size() == 1) in.fit = parts->front();
    else in.fit_parts = *parts;
  }
  if (!grasp_path.empty()) {
    auto j = ReadJsonFile(grasp_path);
    if (!j.ok()) return Fail(j.status());
    if (!j->contains("grasps") || !(*j)["grasps"].is_array())
      return Fail(InvalidInput(DisplayName(grasp_path) + ": grasps: expected a list"));
    // "best" is null when no candidate is feasible: then draw them all in file order.
    const int best = j->contains("best") && (*j)["best"].is_number_integer() ? (*j)["best"].get<int>() : 0;
    const auto& grasps = (*j)["grasps"];
    for (int pass = 0; pass < 2; ++pass)  // the chosen candidate first
      for (int i = 0; i < static_cast<int>(grasps.size()); ++i) {
        if ((pass == 0) != (i == best)) continue;
        auto hand = HandPoseFromJson(grasps[i], DisplayName(grasp_path) + ": grasps[" + std::to_string(i) + "]");
        if (!hand.ok()) return Fail(hand.status());
        in.hands.push_back(*hand);
      }
  }
  if (!truth_path.empty()) {
    auto truth = ReadSceneTruth(truth_path);
    if (!truth.ok()) return Fail(truth.status());
    if (show_truth) in.truth = truth->truth.surface();
    in.table = truth->table;
  }
  auto png = RenderPng(in, o);
  if (!png.ok()) return Fail(png.status());
  if (Status s = WriteFileAtomically(output, *png); !s.ok()) return Fail(s);
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  return RunTool("sq-eval", [&]() -> int {
    const std::map<std::string, int (*)(int, char**)> commands = {
        {"scene", RunScene}, {"score", RunScore}, {"aggregate", RunAggregate}, {"render", RunRender}, {"batch", RunBatch}};
    if (argc < 2 || std::strcmp(argv[1], "-h") == 0 || std::strcmp(argv[1], "--help") == 0) {
      std::cout << "Usage: sq-eval SUBCOMMAND [options]\n\nBenchmark scenes, scores against ground truth, batch "
                   "evaluation and pictures for the superquadric grasping toolkit.\n\n"
                << kSubcommands << "\n" << ExitCodeHelp();
      return argc < 2 ? kExitUsage : kExitOk;
    }
    if (std::strcmp(argv[1], "--version") == 0) {
      OptionTable t({"sq-eval", "", "", ""});
      return t.Parse(argc, argv, 0).exit_code;
    }
    const auto it = commands.find(argv[1]);
    if (it == commands.end()) {
      std::cerr << "sq-eval: unknown subcommand '" << argv[1] << "'\n" << kSubcommands;
      return kExitUsage;
    }
    return it->second(argc - 1, argv + 1);
  });
}
