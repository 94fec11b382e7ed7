// sq-grasp: the hand pose for a fitted superquadric (paper Eq. 3), per hand of a robot file; on a
// multi-part model (sq-fit --parts), per part within the hand's aperture (sq/grasp/grasp_parts.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "cli.h"
#include "sq/grasp/camera_pose.h"
#include "sq/grasp/grasp.h"
#include "sq/grasp/grasp_parts.h"
#include "sq/grasp/robot.h"
#include "sq/io/file_io.h"
#include "sq/io/fit_document.h"
#include "sq/io/json_io.h"

namespace {

using namespace sq;

// The superquadric of a fit document ({"superquadric": {...}}) or a bare block, and the document's
// "parts" list when it has one (sq-fit --parts), else that one superquadric.
struct Model {
  Superquadric whole;
  std::vector<Superquadric> parts;
};
Expected<Model> LoadModel(const std::string& path) {
  auto doc = ReadFitDocument(path, FitDocumentForm::kModelOrBlock);
  if (!doc.ok()) return doc.status();
  return Model{*doc->model, std::move(doc->parts)};
}

// Obstacles: {"obstacles": [block, ...]} or a bare list of superquadric blocks.
Expected<std::vector<Superquadric>> LoadObstacles(const std::string& path) {
  auto doc = ReadJsonFile(path);
  if (!doc.ok()) return doc.status();
  const std::string name = DisplayName(path);
  const nlohmann::json list = doc->is_object() && doc->contains("obstacles") ? doc->at("obstacles") : *doc;
  if (!list.is_array()) return InvalidInput(name + ": expected {\"obstacles\": [superquadric, ...]}");
  std::vector<Superquadric> out;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const nlohmann::json& b = list[i].is_object() && list[i].contains("superquadric") ? list[i]["superquadric"] : list[i];
    auto s = SuperquadricFromJson(b, name + ": obstacles[" + std::to_string(i) + "]");
    if (!s.ok()) return s.status();
    out.push_back(*s);
  }
  return out;
}

std::string FormatPoint(const Vector3d& p) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "(%.4f, %.4f, %.4f)", p.x(), p.y(), p.z());
  return buf;
}

Plane ToRoot(const Plane& p_input, const Isometry3d& root_from_input) {
  const Vector3d n = root_from_input.linear() * p_input.normal;
  return {n, p_input.offset - n.dot(root_from_input.translation())};
}

// Where the input frame sits in the robot's root frame: one of --root-from-input (16 numbers or a
// calibration file), --root-from-table (the table seen in the input frame put on the robot's) and
// --head-joints (the robot's eye chain), else the robot file's root_from_camera, else identity.
struct FrameArguments {
  std::string root_from_input;
  bool root_from_table = false;
  std::vector<double> head_joints_deg;
  std::string eye = "left";
};

bool LooksLikeNumbers(const std::string& text) {
  return text.find(',') != std::string::npos && text.find_first_not_of("0123456789+-.eE, ") == std::string::npos;
}

Expected<Isometry3d> ResolveRootFromInput(const FrameArguments& f, const RobotDescription& robot,
                                          const std::optional<Plane>& table_input, const Superquadric& model) {
  const int given = !f.root_from_input.empty() + f.root_from_table + !f.head_joints_deg.empty();
  if (given > 1) return InvalidArgument("give one of --root-from-input, --root-from-table and --head-joints");
  if (LooksLikeNumbers(f.root_from_input)) {
    std::vector<double> v;
    for (std::size_t at = 0; at <= f.root_from_input.size();) {
      const std::size_t comma = std::min(f.root_from_input.find(',', at), f.root_from_input.size());
      v.push_back(std::strtod(f.root_from_input.substr(at, comma - at).c_str(), nullptr));
      at = comma + 1;
    }
    Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
    if (v.size() == 16) m = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(v.data());
    if (v.size() != 16 || !m.allFinite() || !IsRotation(m.topLeftCorner<3, 3>(), 1e-4) ||
        (m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9)
      return InvalidArgument("--root-from-input: expected 16 numbers, a rigid transform (rotation block, last row "
                             "0 0 0 1), or a file");
    Isometry3d out;
    out.matrix() = m;
    out.linear() = NearestRotation(m.topLeftCorner<3, 3>());
    return out;
  }
  if (!f.root_from_input.empty()) return ReadRootFromCamera(f.root_from_input);
  if (f.root_from_table) {
    if (!table_input) return InvalidArgument("--root-from-table needs --table or --plane (the table in the input frame)");
    if (!robot.table_root || !robot.placement_object_root)
      return InvalidInput(robot.source + ": --root-from-table needs table.plane and placement.object_position");
    TablePlacement p;
    p.table_camera = *table_input;
    p.table_root = *robot.table_root;
    p.view_direction_root = robot.placement_view_direction_root;
    p.anchor_camera = model.center;
    p.anchor_root = *robot.placement_object_root;
    auto placed = RootFromCameraOnTable(p);
    if (!placed.ok()) return placed.status().WithContext("--root-from-table");
    return placed;
  }
  if (!f.head_joints_deg.empty()) {
    Eigen::VectorXd q(static_cast<Eigen::Index>(f.head_joints_deg.size()));
    for (Eigen::Index i = 0; i < q.size(); ++i) q[i] = f.head_joints_deg[i] * M_PI / 180.0;
    return RootFromEye(robot, f.eye, q);
  }
  return robot.root_from_camera.value_or(Isometry3d::Identity());
}

// The table in the input frame from --plane or --table, nullopt when neither is given.
Expected<std::optional<Plane>> LoadTable(const std::vector<double>& plane, const std::string& table_path) {
  if (!plane.empty()) {
    auto p = PlaneFromCoefficients(Vector4d(plane[0], plane[1], plane[2], plane[3]));
    if (!p.ok()) return p.status().WithContext("--plane");
    return std::optional<Plane>(*p);
  }
  if (table_path.empty()) return std::optional<Plane>();
  auto doc = ReadJsonFile(table_path);
  if (!doc.ok()) return doc.status();
  auto p = PlaneFromJson(*doc, DisplayName(table_path));
  if (!p.ok()) return p.status();
  return std::optional<Plane>(*p);
}

int Run(int argc, char** argv) {
  std::string robot_path, hand = "both", table_path, cost = "e1", mesh_path, obstacles_path, output = "-";
  std::vector<double> plane, viewpoint;
  FrameArguments frame;
  double view_cone_deg = 45.0, joint_margin_deg = 5.0;
  GraspOptions options;
  bool no_stretch = false, no_ik = false, no_parts = false, no_closing_span = false, no_weight_in_grip = false;
  cli::OptionTable t({"sq-grasp", "--robot FILE [options] [FIT.json|-]",
                      "Computes a grasp pose per hand for the superquadric of FIT.json (sq-fit output, or a bare "
                      "superquadric block) standing on a support plane: paper Eq. 3 solved with Ipopt (analytic "
                      "first derivatives, several starts), then reachability by inverse kinematics on the arm "
                      "chain of the robot file. Writes the grasp JSON (best, grasps, superquadric) in the input "
                      "frame. Exit 4 (the JSON still written, saying why) when no hand has a feasible grasp.",
                      "  sq-fit view.pcd | sq-grasp --robot robot/icub.yaml --hand both -o grasp.json\n"
                      "  sq-grasp --robot robot/icub.yaml --plane 0,0,1,0.19 --mesh hand.ply fit.json"});
  t.String("robot", 'r', "FILE", "robot description (YAML), required", &robot_path);
  t.Choice("hand", 0, "hand(s) to try", {"right", "left", "both"}, &hand);
  t.String("table", 0, "FILE", "support plane JSON {\"plane\": [a,b,c,d]} in the input frame (sq-filter output)",
           &table_path);
  t.Doubles("plane", 0, "a,b,c,d", "support plane in the input frame, normal towards the object", 4, &plane);
  t.String("root-from-input", 0, "16 numbers|FILE", "4x4 row-major transform from the input frame to the robot root "
           "frame, or a calibration file holding it (12 or 16 numbers, or JSON {\"root_from_camera\": 4x4}) "
           "(default: the robot file's root_from_camera, else identity)", &frame.root_from_input);
  t.Flag("root-from-table", 0, "the input frame is a camera's: put the table it saw (--table or --plane) on the robot "
         "file's table.plane, the model's centre over placement.object_position, the camera looking along "
         "placement.view_direction", &frame.root_from_table);
  t.Doubles("head-joints", 0, "DEG,...", "the input frame is the camera of the robot's --eye at these joint angles "
            "(the robot file's eyes chain, in its order; iCub: torso pitch, roll, yaw, neck pitch, roll, yaw, eyes "
            "tilt, eye pan) [deg]", 0, &frame.head_joints_deg);
  t.String("eye", 0, "NAME", "with --head-joints: the eye chain of the robot file (iCub: left or right)", &frame.eye);
  t.Choice("cost", 0, "cost form: e1 = (F^e1 - 1)^2, f = (F - 1)^2 (paper Eq. 3)", {"e1", "f"}, &cost);
  t.Int("points", 'L', "N", "points on the palm-side half of the hand ellipsoid (0: robot file)",
        &options.hand.num_points, 0, 10000);
  t.Int("starts", 0, "N", "Ipopt starts per hand", &options.starts.count, 1, 24);
  t.Double("table-margin", 0, "M", "clearance of the sampled points above the table [m] (negative: robot file)",
           &options.table.margin_m);
  t.Doubles("viewpoint", 0, "x,y,z", "position of the camera that saw the object (input frame) [m]: prefer the palm "
            "facing the object along the viewing direction, robust to the fit's error on the hidden side (docs/sq-grasp.md)",
            3, &viewpoint);
  t.Double("view-cone", 0, "DEG", "with --viewpoint: the palm normal within DEG of the viewing direction when a hand "
           "can reach it", &view_cone_deg, 1.0, 180.0);
  t.String("obstacles", 0, "FILE", "JSON list of superquadric obstacles (input frame)", &obstacles_path);
  t.Double("aperture", 0, "M", "the hand's aperture [m]: prefer grasps closing across a model width of at most M; a "
           "multi-part model: grasp the parts whose smallest width is at most M, the others are obstacles",
           &options.hand.aperture_m, 1e-3, 1.0);
  t.Double("closing-margin", 0, "M", "room for the model's error within the hand's closing span (robot file's "
           "max_aperture_m along closing_axis) [m]: prefer grasps whose model width along the closing axis is at most "
           "the span less M", &options.hand.closing_margin_m, 0.0, 1.0);
  t.Double("pregrasp-clearance", 0, "M", "prefer grasps whose open hand at the pregrasp (points from the hand's x "
           "axis out to the robot file's table_points) keeps M of radial clearance from the model and M above the table [m] (negative: off)",
           &options.hand.pregrasp_clearance_m, -1.0, 1.0);
  t.Double("closing-table-fraction", 0, "F", "prefer grasps whose digits (robot file's hand_model), closing from open, "
           "do not touch the table before a fraction F of their range unless they touched the model (0: off)",
           &options.hand.closing_table_fraction, 0.0, 1.0);
  t.Flag("no-weight-in-grip", 0, "do not prefer grasps with gravity's line through the model's centre passing through "
         "the closed digits' grip box (robot file's hand_model)", &no_weight_in_grip);
  t.Flag("no-closing-span", 0, "ignore the robot file's closing span (closing_axis, max_aperture_m)", &no_closing_span);
  t.Flag("no-parts", 0, "grasp the single \"superquadric\" of a multi-part model, ignoring its \"parts\"", &no_parts);
  t.Flag("no-stretch", 0, "do not stretch the hand ellipsoid to the object's largest semi-axis", &no_stretch);
  t.Flag("no-ik", 0, "skip the reachability check", &no_ik);
  t.Double("joint-margin", 0, "DEG", "IK: keep every joint DEG from its limits where the pose allows (0: off); "
           "joints still within DEG of a limit are listed in joints_near_limit", &joint_margin_deg, 0.0, 90.0);
  t.String("mesh", 0, "FILE.ply", "also write the posed hand ellipsoids and hand frame axes (PLY)", &mesh_path);
  t.Output(&output);
  auto parsed = t.Parse(argc, argv, 1);
  if (parsed.exit_now) return parsed.exit_code;
  if (robot_path.empty()) return cli::Fail(InvalidArgument("--robot FILE is required"));
  if (!plane.empty() && !table_path.empty()) return cli::Fail(InvalidArgument("give --table or --plane, not both"));
  const std::string input = parsed.positional.empty() ? "-" : parsed.positional[0];
  options.cost = cost == "f" ? GraspCost::kInsideOutside : GraspCost::kInsideOutsidePowerE1;
  options.hand.stretch_for_lifting = !no_stretch;
  options.hand.closing_span = !no_closing_span;
  options.hand.weight_in_grip = !no_weight_in_grip;
  options.reachability.check = !no_ik;
  options.reachability.ik.joint_limit_margin_rad = joint_margin_deg * M_PI / 180.0;

  auto robot = ReadRobotFile(robot_path);
  if (!robot.ok()) return cli::Fail(robot.status());
  auto model = LoadModel(input);
  if (!model.ok()) return cli::Fail(model.status());
  auto loaded_table = LoadTable(plane, table_path);
  if (!loaded_table.ok()) return cli::Fail(loaded_table.status());
  std::optional<Plane> table_input = *loaded_table, table_root;
  auto resolved = ResolveRootFromInput(frame, *robot, table_input, model->whole);
  if (!resolved.ok()) return cli::Fail(resolved.status());
  const Isometry3d root_from = *resolved;
  cli::Detail("root_from_input: camera (input origin) at " + FormatPoint(root_from.translation()) + " in the root frame");
  if (const auto camera = cli::PointIfGiven(viewpoint)) options.viewpoint.position_root = root_from * *camera;
  options.viewpoint.half_angle_rad = view_cone_deg * M_PI / 180.0;

  if (table_input) {
    table_root = ToRoot(*table_input, root_from);
  } else if (robot->table_root) {
    table_root = robot->table_root;
    table_input = ToRoot(*table_root, root_from.inverse());
  }
  if (!obstacles_path.empty()) {
    auto obs = LoadObstacles(obstacles_path);
    if (!obs.ok()) return cli::Fail(obs.status());
    for (Superquadric s : *obs) {
      s.center = root_from * s.center;
      s.rotation = root_from.linear() * s.rotation;
      options.obstacles.push_back(s);
    }
  }

  auto to_root = [&](Superquadric s) {
    s.center = root_from * s.center;
    s.rotation = root_from.linear() * s.rotation;
    return s;
  };
  const std::vector<std::string> hands =
      hand == "both" ? std::vector<std::string>{"right", "left"} : std::vector<std::string>{hand};
  const bool by_parts = model->parts.size() > 1 && !no_parts;
  PartsGraspResult parts_result;
  if (by_parts) {
    std::vector<Superquadric> parts_root;
    for (const Superquadric& s : model->parts) parts_root.push_back(to_root(s));
    parts_result = ComputePartsGrasps(parts_root, table_root, *robot, hands, options);
    cli::Info(std::to_string(parts_result.graspable.size()) + " of " + std::to_string(parts_root.size()) +
              " parts within the aperture");
  } else {
    parts_result.result = ComputeGrasps(to_root(model->whole), table_root, *robot, hands, options);
  }
  const GraspResult& result = parts_result.result;
  if (!result.status.ok() && result.status.code() != StatusCode::kInfeasible) return cli::Fail(result.status);

  for (const auto& g : result.grasps)
    cli::Info(g.hand + ": " + (g.feasible ? "feasible" : "infeasible") + ", cost " + std::to_string(g.cost) +
              ", reachable " + (g.reach && g.reach->reachable ? "yes" : "no") + ", " + std::to_string(g.time_ms) +
              " ms (" + std::to_string(g.starts_feasible) + "/" + std::to_string(g.starts_tried) + " starts feasible)");
  const nlohmann::json doc = by_parts ? PartsGraspResultToJson(parts_result, model->parts, table_input, root_from)
                                      : GraspResultToJson(result, model->whole, table_input, root_from);
  if (Status st = WriteJsonFile(doc, output); !st.ok()) return cli::Fail(st);
  if (!mesh_path.empty()) {
    TriangleMesh mesh;
    for (const auto& g : result.grasps)
      if (g.start_chosen >= 0) mesh.Append(GraspMesh(g, root_from.inverse()));
    if (Status st = WriteFileAtomically(mesh_path, EncodePlyMesh(mesh)); !st.ok()) return cli::Fail(st);
  }
  if (!result.status.ok()) return cli::Fail(result.status);
  if (!result.message.empty()) cli::Warn(result.message);
  return cli::kExitOk;
}

}  // namespace

int main(int argc, char** argv) { return sq::cli::RunTool("sq-grasp", [&] { return Run(argc, argv); }); }
