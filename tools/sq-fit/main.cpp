// sq-fit: fit one superquadric to a single-view point cloud (paper Eq. 2) and write the
// fitted-model JSON of docs/design.md; optionally a PLY mesh of the fitted surface. With --parts,
// also a multi-superquadric model (sq/fit/parts.h): the "parts" list beside the single fit.
#include <string>
#include <vector>

#include "cli.h"
#include "sq/core/cloud.h"
#include "sq/core/mesh.h"
#include "sq/core/plane.h"
#include "sq/fit/fit.h"
#include "sq/metrics/metrics.h"
#include "sq/fit/parts.h"
#include "sq/io/file_io.h"
#include "sq/io/json_io.h"
#include "tool_io.h"

namespace {

using namespace sq;

// The command line: the library options it binds directly, and the values it turns into them.
struct Arguments {
  FitOptions fit;
  PartsOptions parts_options;
  bool parts = false;
  std::string output = "-", mesh_path;
  // Choice names, read into `fit` after parsing.
  std::string solver = FitSolverName(fit.solve.solver), cost = FitCostName(fit.solve.cost),
              loss = FitLossName(fit.loss.kind), prior = FitPriorName(fit.exponents.prior),
              hessian = FitHessianName(fit.solve.ipopt_hessian);
  bool no_restarts = false;
  std::vector<double> start_epsilon, plane;
  std::string table_path, viewpoint = "auto";
};

void DeclareFitOptions(cli::OptionTable& t, Arguments& a) {
  FitOptions& o = a.fit;
  t.Choice("solver", 0,
           "optimiser: lm (Levenberg-Marquardt, the fit's own), ceres (the same in Ceres) or ipopt (interior point)",
           {"lm", "ceres", "ipopt"}, &a.solver);
  t.Choice("cost", 0,
           "residual: fe1 = sqrt(a1a2a3)(F^e1-1), eq2 = sqrt(a1a2a3)(F-1), radial = |p|(1-F^(-e1/2)), "
           "euclidean = radial x cos(ray, normal)",
           {"fe1", "eq2", "radial", "euclidean"}, &a.cost);
  t.Flag("robust", 0,
         "outlier model: Gaussian-plus-uniform mixture fitted by EM, with candidate switching and a start from "
         "the densest points (--loss stays on top of the mixture's weights)",
         &o.robust.enabled);
  t.Choice("loss", 0, "robust loss against outliers", {"cauchy", "huber", "none"}, &a.loss);
  t.Double("loss-scale", 0, "C", "robust loss scale, share of the object's largest half-extent", &o.loss.scale, 1e-6,
           1.0);
  t.Double("size-prior", 0, "K", "weight of the smallest-model prior (scaled by the noise level; only without a camera, "
           "--viewpoint none; 0 = off)",
           &o.size_prior.weight, 0.0, 1e6);
  t.Choice("prior", 0, "shape prior (bounds on the exponents)", {"none", "box", "cylinder", "sphere"}, &a.prior);
  t.Double("min-epsilon", 0, "E", "lowest exponent without a prior", &o.exponents.min, 0.01, 1.99);
  t.Double("max-epsilon", 0, "E", "highest exponent without a prior", &o.exponents.max, 0.01, 1.99);
  t.Int("denoise-neighbours", 0, "K",
        "moving-least-squares denoising: move each point onto a quadric fitted to its K nearest neighbours "
        "when the measured noise exceeds --denoise-min-noise x the point spacing (0 = off; not with --robust)",
        &o.denoise.neighbours, 0, 1000);
  t.Double("denoise-min-noise", 0, "R", "least measured noise, as a share of the point spacing, that is denoised",
           &o.denoise.min_noise, 0.0, 1e6);
  t.Size("points", 'n', "N", "points used by the final solve (random subset; 0 = all)", &o.sampling.max_points);
  t.Flag("no-restarts", 0, "solve from the principal-axis guess only (no symmetric candidates)", &a.no_restarts);
  t.Size("candidate-points", 0, "N", "points used to rank the candidate initial guesses", &o.candidates.points, 11);
  t.Doubles("start-epsilon", 0, "e1,e2",
            "exponents every candidate starts from, each in (0, 2) (default 1,1; 0.5,1 finds more cylinders seen "
            "from the side but is worse on some other views, docs/sq-fit.md)",
            2, &a.start_epsilon);
  t.Int("max-iterations", 0, "N", "iteration limit of the final solve", &o.solve.max_iterations, 1, 100000);
  t.Double("tolerance", 0, "T", "convergence tolerance of the solver", &o.solve.tolerance, 1e-14, 1.0);
  t.Choice("hessian", 0, "Ipopt Hessian: Gauss-Newton matrix or L-BFGS", {"gauss-newton", "lbfgs"}, &a.hessian);
  t.String("table", 0, "FILE",
           "support plane JSON {\"plane\": [a,b,c,d]} (sq-filter output): keep the model above the table",
           &a.table_path);
  t.Doubles("plane", 0, "a,b,c,d", "support plane in the cloud's frame, normal towards the object", 4, &a.plane);
  t.String("viewpoint", 0, "auto|X,Y,Z|pcd|none",
           "camera centre in the cloud's frame and units: the model's surface facing it must be covered by "
           "points. 'pcd': the input PCD's VIEWPOINT translation (required); 'auto': that translation when the "
           "input is a PCD whose VIEWPOINT is not at the origin, a zero VIEWPOINT when the points lie in "
           "front of it (+z) and the viewing side estimated from them agrees (a camera-frame cloud), else "
           "the estimated side; 'none': no "
           "camera and no estimate",
           &a.viewpoint);
  t.Double("support-weight", 0, "W", "weight of the above-the-table penalty", &o.support.weight, 1e-6, 1e12);
}

void DeclareOutputOptions(cli::OptionTable& t, Arguments& a) {
  PartsOptions& po = a.parts_options;
  t.Flag("parts", 0,
         "also split the cloud into parts, one superquadric each, merging parts one superquadric explains: "
         "\"parts\" list in the JSON (\"superquadric\" stays the single fit of the whole cloud)",
         &a.parts);
  t.Int("parts-depth", 0, "D", "--parts: recursive principal-axis splits, at most 2^D parts", &po.max_depth, 0, 5);
  t.Size("parts-min-points", 0, "N", "--parts: least points of a part (and of a segment to split)",
         &po.min_points_per_part, 11);
  t.Double("parts-tolerance", 0, "T",
           "--parts: merge two parts when their union's mean distance is within (1 + T) of the worse part's",
           &po.merge_tolerance, 0.0, 10.0);
  t.Output(&a.output, "fitted-model JSON, '-' for stdout");
  t.String("mesh", 0, "FILE.ply", "also write the fitted surface as a PLY mesh (--parts: every part's)", &a.mesh_path);
  t.Seed(&a.fit.sampling.seed);
}

// The parsed choices, exponents and support plane into `a.fit`; returns the --viewpoint value
// (a point is set in `a.fit` already, a keyword waits for the cloud).
Expected<cli::PointOrKeyword> ResolveFitOptions(Arguments& a) {
  FitOptions& o = a.fit;
  o.solve.solver = *ParseFitSolver(a.solver);
  o.solve.cost = *ParseFitCost(a.cost);
  o.loss.kind = *ParseFitLoss(a.loss);
  o.exponents.prior = *ParseFitPrior(a.prior);
  o.solve.ipopt_hessian = *ParseFitHessian(a.hessian);
  o.candidates.restarts = !a.no_restarts;
  const std::vector<double>& e = a.start_epsilon;
  if (!e.empty()) {
    if (!(e[0] > 0.0 && e[0] < 2.0 && e[1] > 0.0 && e[1] < 2.0))
      return InvalidArgument("--start-epsilon: expected two exponents in (0, 2)");
    o.candidates.start_epsilon1 = e[0];
    o.candidates.start_epsilon2 = e[1];
  }
  if (!a.plane.empty() && !a.table_path.empty()) return InvalidArgument("give --table or --plane, not both");
  if (!a.plane.empty()) {
    auto p = PlaneFromCoefficients(Eigen::Vector4d(a.plane[0], a.plane[1], a.plane[2], a.plane[3]));
    if (!p.ok()) return p.status().WithContext("--plane");
    o.support.plane = *p;
  } else if (!a.table_path.empty()) {
    auto doc = ReadJsonFile(a.table_path);
    if (!doc.ok()) return doc.status();
    auto p = PlaneFromJson(*doc, DisplayName(a.table_path));
    if (!p.ok()) return p.status();
    o.support.plane = *p;
  }
  auto camera = cli::ParsePointOrKeyword("viewpoint", a.viewpoint, {"auto", "pcd", "none"});
  if (!camera.ok()) return camera.status();
  if (camera->keyword.empty())
    o.coverage.viewpoint = Eigen::Vector3d(camera->point[0], camera->point[1], camera->point[2]);
  if (const Status s = ValidateFitOptions(o); !s.ok()) return s;
  return camera;
}

// A zero VIEWPOINT is a camera at the origin only for a camera-frame cloud: the points' centroid
// within 60 degrees of the optical axis +z (the PCD convention). Not every zero VIEWPOINT: tools
// that do not know the sensor write one too (sq-filter on a text cloud), and a root-frame cloud's
// origin is no camera (the iCub's is its waist, 40 degrees off the eyes as seen from the objects).
bool InFrontOfOrigin(const PointCloud& cloud) {
  if (cloud.points.empty()) return false;
  const Eigen::Vector3d centroid = Centroid(cloud);
  return centroid.z() > 0.5 * centroid.norm();
}

// --viewpoint pcd|auto: the camera from the input PCD's VIEWPOINT line.
Status ViewpointFromCloud(const std::string& keyword, const PointCloud& cloud, const std::string& input,
                          FitOptions* o) {
  if (keyword == "pcd") {
    if (!cloud.sensor_origin.has_value())
      return InvalidInput(DisplayName(input) + ": --viewpoint pcd: the input has no PCD VIEWPOINT line");
    o->coverage.viewpoint = *cloud.sensor_origin;
  } else if (keyword == "auto" && cloud.sensor_origin.has_value() && !cloud.sensor_origin->isZero()) {
    o->coverage.viewpoint = *cloud.sensor_origin;
  } else if (keyword == "auto" && cloud.sensor_origin.has_value() && InFrontOfOrigin(cloud)) {
    o->coverage.suggested_viewpoint = *cloud.sensor_origin;  // a zero VIEWPOINT: used if the estimate agrees
  } else if (keyword == "none") {
    o->coverage.estimate = false;
  }
  return Status::Ok();
}

// --parts: the multi-superquadric model beside the single fit `single`, into `doc` ("parts" and
// fit.parts) and `meshed` (every part's superquadric).
Status AddParts(const PointCloud& cloud, const std::string& input, const Arguments& a, const FitResult& single,
                nlohmann::json* doc, std::vector<Superquadric>* meshed) {
  auto split = FitParts(cloud, PartFitterFor(a.fit), a.parts_options);
  if (!split.ok()) return split.status().WithContext(DisplayName(input) + ": --parts");
  std::vector<Superquadric> models;
  nlohmann::json list = nlohmann::json::array();
  for (const auto& part : split->parts) {
    models.push_back(part.model);
    list.push_back(part.ToJson());
  }
  *meshed = models;
  (*doc)["parts"] = list;
  nlohmann::json stats = split->ToJson();
  // Every input point against each model's whole surface: the single fit and the union of parts.
  stats["mean_distance_m"] = MeanDistanceToUnion(models, cloud.points);
  stats["single_mean_distance_m"] = MeanDistanceToUnion({single.superquadric}, cloud.points);
  (*doc)["fit"]["parts"] = stats;
  cli::Info(DisplayName(input) + ": " + std::to_string(split->parts.size()) + " parts (" +
            std::to_string(split->leaves) + " leaves, " + std::to_string(split->merges) + " merges, " +
            std::to_string(split->fits) + " fits), " + std::to_string(split->time_ms) + " ms");
  return Status::Ok();
}

int Run(int argc, char** argv) {
  Arguments a;
  cli::OptionTable t({"sq-fit", "[options] [INPUT|-] [-o OUT|-] [--mesh FILE.ply]",
                      "Fits one superquadric to a single-view point cloud (PCD, PLY or x y z text, from a file "
                      "or stdin) and writes the model as JSON: size, exponents, pose, and how the fit went.",
                      "  sq-fit cloud.pcd -o model.json --mesh model.ply\n"
                      "  sq-filter scene.pcd | sq-fit --prior box | sq-grasp -"});
  DeclareFitOptions(t, a);
  DeclareOutputOptions(t, a);
  const auto parsed = t.Parse(argc, argv, 1);
  if (parsed.exit_now) return parsed.exit_code;
  const auto camera = ResolveFitOptions(a);
  if (!camera.ok()) return cli::Fail(camera.status());

  const std::string input = parsed.positional.empty() ? "-" : parsed.positional[0];
  auto cloud = cli::LoadCloud(input);
  if (!cloud.ok()) return cli::Fail(cloud.status());
  if (const Status s = ViewpointFromCloud(camera->keyword, *cloud, input, &a.fit); !s.ok()) return cli::Fail(s);
  auto fit = FitSuperquadric(*cloud, a.fit);
  if (!fit.ok()) return cli::Fail(fit.status().WithContext(DisplayName(input)));
  const FitResult& r = *fit;
  cli::Info(DisplayName(input) + ": " + std::to_string(r.points_in) + " points (" + std::to_string(r.points_used) +
            " used), " + FitSolverName(r.solver) + " " + r.status + ", " + std::to_string(r.iterations) +
            " iterations, " + std::to_string(r.restarts) + " candidates, " + std::to_string(r.time_ms) + " ms");
  nlohmann::json doc = r.ToJson();
  // fit.viewpoint_source: "pcd" when the camera came from the input's VIEWPOINT line.
  const bool from_pcd = camera->keyword == "pcd" || (camera->keyword == "auto" && cloud->sensor_origin.has_value() &&
                                                      r.viewpoint_source != "estimated");
  if (r.viewpoint.has_value() && from_pcd) doc["fit"]["viewpoint_source"] = "pcd";
  std::vector<Superquadric> meshed = {r.superquadric};  // what --mesh writes
  if (a.parts) {
    if (const Status s = AddParts(*cloud, input, a, r, &doc, &meshed); !s.ok()) return cli::Fail(s);
  }
  if (!a.mesh_path.empty()) {
    TriangleMesh mesh;
    for (const auto& m : meshed) mesh.Append(MeshSuperquadric(m));
    if (const Status s = WriteFileAtomically(a.mesh_path, EncodePlyMesh(mesh)); !s.ok()) return cli::Fail(s);
  }
  doc["input"] = DisplayName(input);
  doc["frame"] = cloud->frame.empty() ? "input" : cloud->frame;
  if (const Status s = WriteJsonFile(doc, a.output); !s.ok()) return cli::Fail(s);
  return cli::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  return sq::cli::RunTool("sq-fit", [&]() -> int { return Run(argc, argv); });
}
