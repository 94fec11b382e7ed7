#include "sq/grasp/camera_pose.h"

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "sq/io/file_io.h"

namespace sq {
namespace {

// sin(1 degree): a direction closer than this to the table normal has no heading on the table.
constexpr double kMinHeading = 0.0174524064372835;

// `v` without its component along the unit `n`, normalised; nullopt when under kMinHeading.
std::optional<Vector3d> OnPlane(const Vector3d& v, const Vector3d& n) {
  const Vector3d p = v - v.dot(n) * n;
  if (p.norm() < kMinHeading * v.norm()) return std::nullopt;
  return p.normalized();
}

// Columns: the heading on the table, the table normal, and their cross product.
Matrix3d TableBasis(const Vector3d& heading, const Vector3d& normal) {
  Matrix3d b;
  b.col(0) = heading;
  b.col(1) = normal;
  b.col(2) = heading.cross(normal);
  return b;
}

Expected<Isometry3d> TransformFromNumbers(const std::vector<double>& v, const std::string& name) {
  if (v.size() != 12 && v.size() != 16)
    return InvalidInput(name + ": expected 12 or 16 numbers (a row-major [R | t] or 4x4 matrix), got " +
                        std::to_string(v.size()));
  if (v.size() == 16 && (v[12] != 0 || v[13] != 0 || v[14] != 0 || v[15] != 1))
    return InvalidInput(name + ": the last row of a 4x4 transform must be 0 0 0 1");
  Matrix3d rot;
  Vector3d t;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) rot(i, j) = v[i * 4 + j];
    t(i) = v[i * 4 + 3];
  }
  if (!IsRotation(rot, 1e-4)) return InvalidInput(name + ": the 3x3 block is not a rotation matrix");
  Isometry3d out = Isometry3d::Identity();
  out.linear() = NearestRotation(rot);
  out.translation() = t;
  return out;
}

Expected<Isometry3d> TransformFromJson(const nlohmann::json& doc, const std::string& name) {
  const nlohmann::json* m = &doc;
  std::string where = name;
  if (doc.is_object()) {
    for (const char* key : {"root_from_camera", "root_from_input"})
      if (doc.contains(key)) {
        m = &doc.at(key);
        where = name + ": " + key;
        break;
      }
    if (m == &doc) return InvalidInput(name + ": expected \"root_from_camera\" or \"root_from_input\" (a 4x4 list of rows)");
  }
  std::vector<double> v;
  const auto bad = [&] { return InvalidInput(where + ": expected a 4x4 list of rows of numbers"); };
  if (!m->is_array() || m->size() != 4) return bad();
  for (const auto& row : *m) {
    if (!row.is_array() || row.size() != 4) return bad();
    for (const auto& x : row) {
      if (!x.is_number() || !std::isfinite(x.get<double>())) return bad();
      v.push_back(x.get<double>());
    }
  }
  return TransformFromNumbers(v, where);
}

}  // namespace

Expected<Isometry3d> RootFromCameraOnTable(const TablePlacement& p) {
  if (!(p.table_camera.offset > 0))
    return InvalidInput("the camera (the input frame's origin) is not above the table plane (a x + b y + c z + d = " +
                        std::to_string(p.table_camera.offset) +
                        " at it): give the plane with its normal towards the objects and the camera, as sq-filter "
                        "--table writes it");
  const Vector3d n_c = p.table_camera.normal.normalized();
  const Vector3d n_r = p.table_root.normal.normalized();
  auto heading_root = OnPlane(p.view_direction_root, n_r);
  if (!heading_root)
    return InvalidInput("placement.view_direction: along the table normal, so it gives no heading on the table");
  auto heading_camera = OnPlane(Vector3d::UnitZ(), n_c);
  if (!heading_camera) heading_camera = OnPlane(-Vector3d::UnitY(), n_c);  // looking straight down
  Isometry3d out = Isometry3d::Identity();
  out.linear() = TableBasis(*heading_root, n_r) * TableBasis(*heading_camera, n_c).transpose();
  const Vector3d to_anchor = p.anchor_root - out.linear() * p.anchor_camera;
  // Along the normal: n_r . t = d_c - d_r puts the seen table on the robot's; across it the anchor.
  out.translation() = to_anchor - to_anchor.dot(n_r) * n_r + (p.table_camera.offset - p.table_root.offset) * n_r;
  return out;
}

Expected<Isometry3d> RootFromEye(const RobotDescription& robot, const std::string& eye,
                                 const Eigen::VectorXd& joints_rad) {
  const auto it = robot.eyes.find(eye);
  if (it == robot.eyes.end()) {
    std::string names;
    for (const auto& kv : robot.eyes) names += (names.empty() ? "" : ", ") + kv.first;
    return InvalidArgument(robot.source + ": no eye '" + eye + "'" +
                           (names.empty() ? std::string(" (the file has no eyes block)") : " (eyes: " + names + ")"));
  }
  const DhChain& chain = it->second;
  if (joints_rad.size() != chain.NumJoints()) {
    std::string names;
    for (const auto& l : chain.links) names += (names.empty() ? "" : ", ") + l.name;
    return InvalidArgument("eye " + eye + ": expected " + std::to_string(chain.NumJoints()) + " joint angles (" +
                           names + "), got " + std::to_string(joints_rad.size()));
  }
  for (int i = 0; i < chain.NumJoints(); ++i) {
    const DhLink& l = chain.links[i];
    const double q = joints_rad[i];
    if (!std::isfinite(q) || q < l.min_rad - 1e-9 || q > l.max_rad + 1e-9)
      return InvalidArgument("eye " + eye + ": joint " + l.name + " = " + std::to_string(q * 180.0 / M_PI) +
                             " deg is outside its limits " + std::to_string(l.min_rad * 180.0 / M_PI) + ".." +
                             std::to_string(l.max_rad * 180.0 / M_PI) + " deg");
  }
  return chain.Forward(joints_rad);
}

Expected<Isometry3d> ParseRootFromCamera(const std::string& text, const std::string& name) {
  const std::size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return InvalidInput(name + ": empty");
  if (text[first] == '{' || text[first] == '[') {
    const nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
    if (doc.is_discarded()) return InvalidInput(name + ": not valid JSON");
    return TransformFromJson(doc, name);
  }
  std::string spaced = text;
  for (char& c : spaced)
    if (c == ',' || c == ';' || c == '\t' || c == '\r' || c == '\n') c = ' ';
  std::istringstream in(spaced);
  std::vector<double> v;
  for (std::string word; in >> word;) {
    char* end = nullptr;
    const double x = std::strtod(word.c_str(), &end);
    if (end == word.c_str() || *end != '\0' || !std::isfinite(x))
      return InvalidInput(name + ": '" + word + "' is not a number (expected 12 or 16 numbers or JSON)");
    if (v.size() >= 16) return InvalidInput(name + ": expected 12 or 16 numbers, got more");
    v.push_back(x);
  }
  return TransformFromNumbers(v, name);
}

Expected<Isometry3d> ReadRootFromCamera(const std::string& path) {
  auto bytes = ReadFileBytes(path, std::size_t(1) << 20);
  if (!bytes.ok()) return bytes.status();
  return ParseRootFromCamera(*bytes, DisplayName(path));
}

}  // namespace sq
