// sq-eval-report: the subcommands of sq-eval that draw PNGs with OpenCV (aggregate's plots,
// render), in their own program so that sq-eval itself does not load OpenCV (tools/sq-eval/main.cpp
// runs this one for `sq-eval aggregate|render`). Call it as `sq-eval aggregate ...` or directly
// as `sq-eval-report aggregate ...`.
#include <cmath>
#include <iostream>
#include <map>
#include <sstream>

#include "cli.h"
#include "sq/eval/aggregate.h"
#include "sq/eval/scene.h"
#include "sq/eval/score.h"
#include "sq/io/file_io.h"
#include "sq/io/json_io.h"
#include "sq/render/plot.h"
#include "sq/render/render.h"
#include "tool_io.h"

namespace {

using namespace sq;
using namespace sq::cli;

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

// The iCub's eyes in its root frame (SceneOptions::camera_position): root-frame clouds are seen
// from there.
const Vector3d kIcubEyeRoot(-0.05, 0.0, 0.33);

// A cloud in a camera's optical frame (z forward, y down): almost every point in front of z = 0.
bool LooksLikeCameraFrame(const PointCloud& cloud) {
  std::size_t finite = 0, ahead = 0;
  for (const auto& p : cloud.points)
    if (p.allFinite()) ++finite, ahead += p.z() > 0.05 ? 1 : 0;
  return finite > 0 && ahead >= 0.95 * finite;
}

// The side the picture is taken from and the screen's up: the truth's camera, else the cloud's
// non-zero PCD viewpoint, else the camera (origin) of a camera-frame cloud, else the iCub's eyes.
void ChooseView(const std::string& frame, const PointCloud& cloud, const std::optional<PinholeCamera>& truth_camera,
                RenderOptions* o) {
  const bool camera_frame = frame == "camera" || (frame == "auto" && !truth_camera && LooksLikeCameraFrame(cloud));
  const bool viewpoint = cloud.sensor_origin && cloud.sensor_origin->norm() > 0.0;
  if (truth_camera) o->sensor = truth_camera->world_from_camera.translation();
  else if (viewpoint) o->sensor = *cloud.sensor_origin;
  else o->sensor = camera_frame ? Vector3d::Zero() : kIcubEyeRoot;
  o->up = camera_frame ? Vector3d(0.0, -1.0, 0.0) : Vector3d::UnitZ();
}

int RunRender(int argc, char** argv) {
  OptionTable t({"sq-eval render", "--cloud CLOUD [--fit FIT.json] [--grasp GRASP.json] [--truth T.json] -o PNG",
                 "Draws the cloud, the fitted superquadric (orange), the chosen hand's ellipsoid (green; every "
                 "candidate with --all-grasps) with the hand frame's axes (x red, y green, z blue), the table (from "
                 "--table or --truth, translucent) and, with --show-truth, the true shape (a grey veil), with a "
                 "z-buffer and a legend, into a PNG (the paper's Figs. 9-10). Seen from the camera's side when it "
                 "is known (--truth's camera, the PCD VIEWPOINT, the origin of a camera-frame cloud), else from "
                 "the iCub's eyes.",
                 "sq-eval render --cloud c.pcd --fit fit.json --grasp grasp.json --truth t.json -o view.png"});
  std::string cloud_path, fit_path, grasp_path, truth_path, table_path, frame = "auto", output;
  std::vector<double> eye, target;
  RenderOptions o;
  bool show_truth = false, all_grasps = false, no_legend = false;
  t.String("cloud", 0, "FILE", "the point cloud", &cloud_path);
  t.String("fit", 0, "FILE", "sq-fit result", &fit_path);
  t.String("grasp", 0, "FILE", "sq-grasp result", &grasp_path);
  t.String("truth", 0, "FILE", "truth file (adds the true shape, the table and the camera)", &truth_path);
  t.String("table", 0, "FILE", "support plane JSON {\"plane\": [a,b,c,d]} (sq-filter --table), drawn under the object",
           &table_path);
  t.Flag("all-grasps", 0, "draw every hand candidate (default: the chosen one)", &all_grasps);
  t.Choice("frame", 0, "the cloud's frame: camera (optical, y down: drawn with the camera's up), root (z up), auto",
           {"auto", "camera", "root"}, &frame);
  t.Doubles("eye", 0, "X,Y,Z", "viewpoint [m]; default 0.45 m from the target towards the camera", 3, &eye);
  t.Doubles("target", 0, "X,Y,Z", "point looked at [m]; default the middle of the cloud", 3, &target);
  t.Flag("show-truth", 0, "draw the true shape from --truth", &show_truth);
  t.Flag("no-legend", 0, "draw no legend", &no_legend);
  t.Int("width", 0, "PX", "image width", &o.width_px, 64, 4096);
  t.Int("height", 0, "PX", "image height", &o.height_px, 64, 4096);
  t.Double("focal", 0, "PX", "focal length", &o.focal_px, 1.0, 1e5);
  t.Output(&output, "the PNG file");
  auto parsed = t.Parse(argc, argv, 0);
  if (parsed.exit_now) return parsed.exit_code;
  if (output.empty()) return Fail(InvalidArgument("-o PNG is required"));
  o.eye = PointIfGiven(eye);
  o.target = PointIfGiven(target);
  o.legend = !no_legend;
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
    const bool has_best = j->contains("best") && (*j)["best"].is_number_integer();
    const int best = has_best ? (*j)["best"].get<int>() : 0;
    all_grasps = all_grasps || !has_best;
    const auto& grasps = (*j)["grasps"];
    for (int pass = 0; pass < 2; ++pass)  // the chosen candidate first
      for (int i = 0; i < static_cast<int>(grasps.size()); ++i) {
        if ((pass == 0) != (i == best) || (pass == 1 && !all_grasps)) continue;
        auto hand = HandPoseFromJson(grasps[i], DisplayName(grasp_path) + ": grasps[" + std::to_string(i) + "]");
        if (!hand.ok()) return Fail(hand.status());
        in.hands.push_back(*hand);
      }
  }
  std::optional<PinholeCamera> truth_camera;
  if (!truth_path.empty()) {
    auto truth = ReadSceneTruth(truth_path);
    if (!truth.ok()) return Fail(truth.status());
    if (show_truth) in.truth = truth->truth.surface();
    in.table = truth->table;
    truth_camera = truth->camera;
  }
  if (!table_path.empty()) {
    auto doc = ReadJsonFile(table_path);
    if (!doc.ok()) return Fail(doc.status());
    auto plane = PlaneFromJson(*doc, DisplayName(table_path));
    if (!plane.ok()) return Fail(plane.status());
    in.table = *plane;
  }
  ChooseView(frame, in.cloud, truth_camera, &o);
  auto png = RenderPng(in, o);
  if (!png.ok()) return Fail(png.status());
  if (Status s = WriteFileAtomically(output, *png); !s.ok()) return Fail(s);
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  return RunTool("sq-eval", [&]() -> int {
    if (auto code = RunSubcommand(argc, argv, {{"aggregate", RunAggregate}, {"render", RunRender}})) return *code;
    std::cerr << "sq-eval-report: usage: sq-eval-report aggregate|render [options] (see sq-eval --help)\n";
    return kExitUsage;
  });
}
