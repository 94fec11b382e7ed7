#include "sq/grasp/robot.h"

#include <cmath>
#include <limits>

#include <yaml-cpp/yaml.h>

#include "sq/grasp/yaml_fields.h"
#include "sq/io/file_io.h"

namespace sq {
namespace {


// Reading helpers (and sq/grasp/yaml_fields.h): every failure is an InvalidInput naming the field
// path ("hands.right.points"). yaml-cpp throws on conversions; the helpers check types first and
// ParseYaml catches what is left, so nothing escapes ParseRobotYaml.
std::string Join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

using yaml::kDeg;
using yaml::Number;
using yaml::Numbers;
using yaml::UnitVector;

// A rigid transform as 4 rows of 4 numbers (last row 0 0 0 1) whose 3x3 block is a rotation.
Expected<Isometry3d> Transform(const YAML::Node& n, const std::string& path) {
  if (!n || !n.IsSequence() || n.size() != 4) return InvalidInput(path + ": expected 4 rows of 4 numbers");
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    auto row = Numbers(n[r], 4, path + "[" + std::to_string(r) + "]");
    if (!row.ok()) return row.status();
    m.row(r) = row->transpose();
  }
  if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9)
    return InvalidInput(path + ": last row must be 0 0 0 1");
  const Matrix3d r = m.topLeftCorner<3, 3>();
  if (!IsRotation(r, 1e-4)) return InvalidInput(path + ": the 3x3 block is not a rotation (orthonormal, det +1)");
  Isometry3d t = Isometry3d::Identity();
  t.linear() = NearestRotation(r);
  t.translation() = m.topRightCorner<3, 1>();
  return t;
}

Expected<Vector3d> AxisByName(const std::string& name, const std::string& path) {
  const bool neg = !name.empty() && name[0] == '-';
  const std::string a = neg ? name.substr(1) : name;
  Vector3d v;
  if (a == "x") v = Vector3d::UnitX();
  else if (a == "y") v = Vector3d::UnitY();
  else if (a == "z") v = Vector3d::UnitZ();
  else return InvalidInput(path + ": expected one of x, y, z, -x, -y, -z, got '" + name + "'");
  return neg ? Vector3d(-v) : v;
}

Status Require(const YAML::Node& parent, const std::string& key, const std::string& path) {
  if (!parent.IsMap() || !parent[key]) return InvalidInput(Join(path, key) + ": missing");
  return Status::Ok();
}

#define SQ_ASSIGN_OR_RETURN(lhs, expr)      \
  do {                                      \
    auto sq_value_ = (expr);                \
    if (!sq_value_.ok()) return sq_value_.status(); \
    lhs = std::move(*sq_value_);            \
  } while (0)

Status ParseChain(const YAML::Node& n, const std::string& path, DhChain* chain) {
  if (!n.IsMap()) return InvalidInput(path + ": expected a map with base, joints");
  if (n["base"]) SQ_ASSIGN_OR_RETURN(chain->base, Transform(n["base"], Join(path, "base")));
  if (n["tool"]) SQ_ASSIGN_OR_RETURN(chain->tool, Transform(n["tool"], Join(path, "tool")));
  SQ_RETURN_IF_ERROR(Require(n, "joints", path));
  const YAML::Node js = n["joints"];
  const std::string jp = Join(path, "joints");
  if (!js.IsSequence() || js.size() == 0) return InvalidInput(jp + ": expected a list of joints");
  for (std::size_t i = 0; i < js.size(); ++i) {
    const std::string p = jp + "[" + std::to_string(i) + "]";
    const YAML::Node j = js[i];
    if (!j.IsMap()) return InvalidInput(p + ": expected a map {name, a, d, alpha_deg, offset_deg, min_deg, max_deg}");
    DhLink link;
    link.name = j["name"] && j["name"].IsScalar() ? j["name"].Scalar() : "joint" + std::to_string(i);
    for (const char* key : {"a", "d", "alpha_deg", "offset_deg", "min_deg", "max_deg"})
      SQ_RETURN_IF_ERROR(Require(j, key, p));
    SQ_ASSIGN_OR_RETURN(link.a_m, Number(j["a"], p + ".a"));
    SQ_ASSIGN_OR_RETURN(link.d_m, Number(j["d"], p + ".d"));
    double v;
    SQ_ASSIGN_OR_RETURN(v, Number(j["alpha_deg"], p + ".alpha_deg"));
    link.alpha_rad = v * kDeg;
    SQ_ASSIGN_OR_RETURN(v, Number(j["offset_deg"], p + ".offset_deg"));
    link.offset_rad = v * kDeg;
    SQ_ASSIGN_OR_RETURN(v, Number(j["min_deg"], p + ".min_deg"));
    link.min_rad = v * kDeg;
    SQ_ASSIGN_OR_RETURN(v, Number(j["max_deg"], p + ".max_deg"));
    link.max_rad = v * kDeg;
    if (link.min_rad > link.max_rad) return InvalidInput(p + ": min_deg must not exceed max_deg");
    chain->links.push_back(link);
  }
  return Status::Ok();
}

// The grip box of hand_model's digits (HandDescription::grip_min_palm): across the closing axis
// between the digits' bases, across the palm over their bases and radii (a jaw: its half width),
// along the palm normal from the palm out to the farthest a digit reaches (its base plus its
// phalanges' length, or a jaw's length along its direction).
void SetGripBox(const HandModel& model, HandDescription* hand) {
  const double inf = std::numeric_limits<double>::infinity();
  Vector3d lo = Vector3d::Constant(inf), hi = Vector3d::Constant(-inf);
  for (const DigitModel& d : model.digits) {
    const double across = d.slide ? d.half_width_m : d.radius_m;
    double length = 0.0;
    for (double l : d.phalanges_m) length += l;
    if (d.slide) length *= std::abs(d.direction.z());
    lo = lo.cwiseMin(Vector3d(d.base.x(), d.base.y() - across, 0.0));
    hi = hi.cwiseMax(Vector3d(d.base.x(), d.base.y() + across, d.base.z() + length));
  }
  hand->has_grip = !model.digits.empty();
  hand->grip_min_palm = lo;
  hand->grip_max_palm = hi;
}

Status ParseHand(const YAML::Node& n, const std::string& path, HandDescription* hand) {
  if (!n.IsMap()) return InvalidInput(path + ": expected a map");
  for (const char* key : {"ellipsoid", "palm_normal", "points", "workspace", "arm"})
    SQ_RETURN_IF_ERROR(Require(n, key, path));

  const YAML::Node e = n["ellipsoid"];
  const std::string ep = Join(path, "ellipsoid");
  SQ_RETURN_IF_ERROR(Require(e, "size", ep));
  SQ_RETURN_IF_ERROR(Require(e, "center", ep));
  SQ_ASSIGN_OR_RETURN(hand->ellipsoid_size_m, Numbers(e["size"], 3, Join(ep, "size")));
  if (hand->ellipsoid_size_m.minCoeff() <= 0.0) return InvalidInput(Join(ep, "size") + ": semi-axes must be > 0");
  if (e["epsilon"]) {
    SQ_ASSIGN_OR_RETURN(hand->ellipsoid_epsilon, Numbers(e["epsilon"], 2, Join(ep, "epsilon")));
    if (hand->ellipsoid_epsilon.minCoeff() <= 0.0 || hand->ellipsoid_epsilon.maxCoeff() >= 2.0)
      return InvalidInput(Join(ep, "epsilon") + ": exponents must be in (0, 2)");
  }
  SQ_ASSIGN_OR_RETURN(hand->ellipsoid_center_hand, Numbers(e["center"], 3, Join(ep, "center")));
  if (e["rpy_deg"]) {
    Vector3d rpy;
    SQ_ASSIGN_OR_RETURN(rpy, Numbers(e["rpy_deg"], 3, Join(ep, "rpy_deg")));
    hand->hand_from_ellipsoid = RotationFromRpy(rpy * kDeg);
  }
  if (e["stretch_axis"]) {
    const std::string sp = Join(ep, "stretch_axis");
    const std::string s = e["stretch_axis"].IsScalar() ? e["stretch_axis"].Scalar() : "";
    if (s == "x" || s == "0") hand->stretch_axis = 0;
    else if (s == "y" || s == "1") hand->stretch_axis = 1;
    else if (s == "z" || s == "2") hand->stretch_axis = 2;
    else if (s == "none") hand->stretch_axis = -1;
    else return InvalidInput(sp + ": expected x, y, z or none");
  }

  SQ_ASSIGN_OR_RETURN(hand->palm_normal_hand, UnitVector(n["palm_normal"], Join(path, "palm_normal")));
  double points;
  SQ_ASSIGN_OR_RETURN(points, Number(n["points"], Join(path, "points")));
  if (points < 3 || points > 10000 || points != std::floor(points))
    return InvalidInput(Join(path, "points") + ": expected an integer in [3, 10000]");
  hand->num_points = static_cast<int>(points);

  const YAML::Node w = n["workspace"];
  const std::string wp = Join(path, "workspace");
  SQ_RETURN_IF_ERROR(Require(w, "min", wp));
  SQ_RETURN_IF_ERROR(Require(w, "max", wp));
  SQ_ASSIGN_OR_RETURN(hand->workspace_min_root, Numbers(w["min"], 3, Join(wp, "min")));
  SQ_ASSIGN_OR_RETURN(hand->workspace_max_root, Numbers(w["max"], 3, Join(wp, "max")));
  if ((hand->workspace_min_root.array() >= hand->workspace_max_root.array()).any())
    return InvalidInput(wp + ": every min must be below its max");

  if (n["approach_cones"]) {
    const YAML::Node cs = n["approach_cones"];
    const std::string cp = Join(path, "approach_cones");
    if (!cs.IsSequence()) return InvalidInput(cp + ": expected a list of {axis, direction, half_angle_deg}");
    for (std::size_t i = 0; i < cs.size(); ++i) {
      const std::string p = cp + "[" + std::to_string(i) + "]";
      for (const char* key : {"axis", "direction", "half_angle_deg"}) SQ_RETURN_IF_ERROR(Require(cs[i], key, p));
      ApproachCone c;
      c.axis_name = cs[i]["axis"].IsScalar() ? cs[i]["axis"].Scalar() : "";
      SQ_ASSIGN_OR_RETURN(c.axis_hand, AxisByName(c.axis_name, p + ".axis"));
      SQ_ASSIGN_OR_RETURN(c.direction_root, UnitVector(cs[i]["direction"], p + ".direction"));
      double deg;
      SQ_ASSIGN_OR_RETURN(deg, Number(cs[i]["half_angle_deg"], p + ".half_angle_deg"));
      if (deg <= 0.0 || deg > 180.0) return InvalidInput(p + ".half_angle_deg: expected an angle in (0, 180]");
      c.half_angle_rad = deg * kDeg;
      hand->cones.push_back(c);
    }
  }
  if (n["pregrasp_offset"])
    SQ_ASSIGN_OR_RETURN(hand->pregrasp_offset_hand, Numbers(n["pregrasp_offset"], 3, Join(path, "pregrasp_offset")));
  if (const YAML::Node tp = n["table_points"]) {
    if (!tp.IsSequence()) return InvalidInput(Join(path, "table_points") + ": expected a list of [x, y, z]");
    for (std::size_t i = 0; i < tp.size(); ++i) {
      Vector3d v;
      SQ_ASSIGN_OR_RETURN(v, Numbers(tp[i], 3, Join(path, "table_points") + "[" + std::to_string(i) + "]"));
      hand->table_points_hand.push_back(v);
    }
  }
  if (n["closing_axis"] || n["max_aperture_m"]) {
    SQ_RETURN_IF_ERROR(Require(n, "closing_axis", path));
    SQ_RETURN_IF_ERROR(Require(n, "max_aperture_m", path));
    const std::string axis = n["closing_axis"].IsScalar() ? n["closing_axis"].Scalar() : "";
    SQ_ASSIGN_OR_RETURN(hand->closing_axis_hand, AxisByName(axis, Join(path, "closing_axis")));
    SQ_ASSIGN_OR_RETURN(hand->max_aperture_m, Number(n["max_aperture_m"], Join(path, "max_aperture_m")));
    if (!(hand->max_aperture_m > 0.0) || !std::isfinite(hand->max_aperture_m))
      return InvalidInput(Join(path, "max_aperture_m") + ": expected a width > 0 [m]");
  }
  if (n["hand_model"]) {
    HandModel m;
    SQ_RETURN_IF_ERROR(ParseHandModelNode(n, path, &m));
    hand->model = m;
    SetGripBox(m, hand);
  }
  SQ_RETURN_IF_ERROR(ParseChain(n["arm"], Join(path, "arm"), &hand->arm));
  return Status::Ok();
}

// The optional placement {object_position, view_direction} and eyes {name: chain} blocks.
Status ParsePlacementAndEyes(const YAML::Node& root, RobotDescription* robot) {
  if (root["placement"]) {
    const YAML::Node p = root["placement"];
    if (!p.IsMap()) return InvalidInput("placement: expected a map {object_position, view_direction}");
    SQ_RETURN_IF_ERROR(Require(p, "object_position", "placement"));
    Eigen::VectorXd v;
    SQ_ASSIGN_OR_RETURN(v, Numbers(p["object_position"], 3, "placement.object_position"));
    robot->placement_object_root = Vector3d(v);
    if (p["view_direction"])
      SQ_ASSIGN_OR_RETURN(robot->placement_view_direction_root,
                          UnitVector(p["view_direction"], "placement.view_direction"));
  }
  if (root["eyes"]) {
    const YAML::Node e = root["eyes"];
    if (!e.IsMap() || e.size() == 0) return InvalidInput("eyes: expected a map of eye name to chain");
    for (const auto& kv : e) {
      DhChain chain;
      SQ_RETURN_IF_ERROR(ParseChain(kv.second, "eyes." + kv.first.Scalar(), &chain));
      robot->eyes[kv.first.Scalar()] = chain;
    }
  }
  return Status::Ok();
}

Status ParseRobot(const YAML::Node& root, RobotDescription* robot) {
  if (!root.IsMap()) return InvalidInput("expected a YAML map with name, hands");
  if (root["name"] && root["name"].IsScalar()) robot->name = root["name"].Scalar();
  if (root["root_from_camera"])
    SQ_ASSIGN_OR_RETURN(robot->root_from_camera, Transform(root["root_from_camera"], "root_from_camera"));
  if (root["table"]) {
    const YAML::Node t = root["table"];
    if (!t.IsMap()) return InvalidInput("table: expected a map {plane, margin_m, required}");
    if (t["plane"]) {
      Eigen::VectorXd abcd;
      SQ_ASSIGN_OR_RETURN(abcd, Numbers(t["plane"], 4, "table.plane"));
      auto plane = PlaneFromCoefficients(Vector4d(abcd));
      if (!plane.ok()) return plane.status().WithContext("table.plane");
      robot->table_root = *plane;
    }
    if (t["margin_m"]) {
      SQ_ASSIGN_OR_RETURN(robot->table_margin_m, Number(t["margin_m"], "table.margin_m"));
      if (robot->table_margin_m < 0.0) return InvalidInput("table.margin_m: expected >= 0");
    }
    if (t["required"]) {
      bool b;
      if (!t["required"].IsScalar() || !YAML::convert<bool>::decode(t["required"], b))
        return InvalidInput("table.required: expected true or false");
      robot->table_required = b;
    }
  }
  SQ_RETURN_IF_ERROR(ParsePlacementAndEyes(root, robot));
  SQ_RETURN_IF_ERROR(Require(root, "hands", ""));
  const YAML::Node hands = root["hands"];
  if (!hands.IsMap() || hands.size() == 0) return InvalidInput("hands: expected a map of hand name to hand");
  for (const auto& kv : hands) {
    HandDescription hand;
    hand.name = kv.first.Scalar();
    SQ_RETURN_IF_ERROR(ParseHand(kv.second, "hands." + hand.name, &hand));
    robot->hands.push_back(std::move(hand));
  }
  return Status::Ok();
}

}  // namespace

const HandDescription* RobotDescription::FindHand(const std::string& hand_name) const {
  for (const auto& h : hands)
    if (h.name == hand_name) return &h;
  return nullptr;
}

Expected<RobotDescription> ParseRobotYaml(const std::string& text, const std::string& source) {
  RobotDescription robot;
  robot.source = source;
  SQ_RETURN_IF_ERROR(yaml::ParseYaml(text, source, [&](const YAML::Node& root) { return ParseRobot(root, &robot); }));
  return robot;
}

Expected<RobotDescription> ReadRobotFile(const std::string& path) {
  RobotDescription robot;
  robot.source = DisplayName(path);
  SQ_RETURN_IF_ERROR(yaml::ParseYamlFile(path, [&](const YAML::Node& root) { return ParseRobot(root, &robot); }));
  return robot;
}

}  // namespace sq
