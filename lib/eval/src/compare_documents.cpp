// Grasp, plane and generic JSON documents compared field by field (compare.h).
#include <cmath>

#include "compare_format.h"
#include "compare_internal.h"
#include "sq/io/json_io.h"

namespace sq::compare_internal {
namespace {

namespace fmt = compare_format;

bool EndsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// A value that may be absent or null: json() then.
nlohmann::json Field(const nlohmann::json& j, const char* key) {
  return j.is_object() && j.contains(key) ? j[key] : nlohmann::json();
}

void CompareEqual(const nlohmann::json& e, const nlohmann::json& a, const std::string& path, Differences* out) {
  if (e != a) out->push_back({path, fmt::Json(e), fmt::Json(a), "differs", "equal"});
}

Status ComparePosition(const nlohmann::json& e, const nlohmann::json& a, const std::string& path,
                       const CompareOptions& o, Differences* out) {
  auto pe = JsonNumbers(e, "position", 3, "expected " + path);
  if (!pe.ok()) return pe.status();
  auto pa = JsonNumbers(a, "position", 3, "actual " + path);
  if (!pa.ok()) return pa.status();
  const double moved = (*pe - *pa).norm();
  if (moved > o.tolerance_m)
    out->push_back({path + ".position", fmt::Vector(*pe), fmt::Vector(*pa), "moved " + fmt::Millimetres(moved),
                    fmt::Millimetres(o.tolerance_m)});
  return Status::Ok();
}

Status CompareRotation(const nlohmann::json& e, const nlohmann::json& a, const std::string& path,
                       const CompareOptions& o, Differences* out) {
  auto re = JsonMatrix3(e, "rotation", "expected " + path);
  if (!re.ok()) return re.status();
  auto ra = JsonMatrix3(a, "rotation", "actual " + path);
  if (!ra.ok()) return ra.status();
  // The angle of the relative rotation R_e^T R_a: trace = 1 + 2 cos(angle).
  const double c = std::clamp(((re->transpose() * *ra).trace() - 1.0) / 2.0, -1.0, 1.0);
  const double angle = std::acos(c);
  if (angle > o.tolerance_rad)
    out->push_back({path + ".rotation", fmt::Matrix(*re), fmt::Matrix(*ra), "turned by " + fmt::Degrees(angle),
                    fmt::Degrees(o.tolerance_rad)});
  return Status::Ok();
}

Status CompareCandidate(const nlohmann::json& e, const nlohmann::json& a, const std::string& path,
                        const CompareOptions& o, Differences* out) {
  CompareEqual(Field(e, "hand"), Field(a, "hand"), path + ".hand", out);
  SQ_RETURN_IF_ERROR(ComparePosition(e, a, path, o, out));
  SQ_RETURN_IF_ERROR(CompareRotation(e, a, path, o, out));
  if (e.contains("pregrasp") || a.contains("pregrasp"))
    SQ_RETURN_IF_ERROR(ComparePosition(Field(e, "pregrasp"), Field(a, "pregrasp"), path + ".pregrasp", o, out));
  CompareEqual(Field(e, "feasible"), Field(a, "feasible"), path + ".feasible", out);
  CompareEqual(Field(Field(e, "reachability"), "reachable"), Field(Field(a, "reachability"), "reachable"),
               path + ".reachability.reachable", out);
  // The pregrasp's IK when both documents have one (older documents have none); joint angles and
  // joints_near_limit are the IK's choice among equivalent postures, not compared.
  const nlohmann::json pre_e = Field(Field(e, "pregrasp"), "reachability"), pre_a = Field(Field(a, "pregrasp"), "reachability");
  if (pre_e.is_object() && pre_a.is_object())
    CompareEqual(Field(pre_e, "reachable"), Field(pre_a, "reachable"), path + ".pregrasp.reachability.reachable", out);
  return Status::Ok();
}

std::string Joined(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

}  // namespace

bool NumbersClose(double a, double b, double tolerance_rel) {
  return std::abs(a - b) <= 1e-9 + tolerance_rel * std::max(std::abs(a), std::abs(b));
}

void CompareGenericJson(const nlohmann::json& e, const nlohmann::json& a, const std::string& path,
                        const CompareOptions& o, Differences* out) {
  if (e.is_number() && a.is_number()) {
    if (!NumbersClose(e.get<double>(), a.get<double>(), o.tolerance_rel))
      out->push_back({path, fmt::Json(e), fmt::Json(a), "differs by " + fmt::Number(std::abs(e.get<double>() - a.get<double>())),
                      "relative " + fmt::Number(o.tolerance_rel)});
  } else if (e.is_object() && a.is_object()) {
    for (const auto& [key, value] : e.items()) {
      if (EndsWith(key, "_ms")) continue;
      if (!a.contains(key))
        out->push_back({Joined(path, key), fmt::Json(value), "(missing)", "missing", "present"});
      else
        CompareGenericJson(value, a[key], Joined(path, key), o, out);
    }
    for (const auto& [key, value] : a.items())
      if (!EndsWith(key, "_ms") && !e.contains(key))
        out->push_back({Joined(path, key), "(missing)", fmt::Json(value), "new field", "absent"});
  } else if (e.is_array() && a.is_array()) {
    if (e.size() != a.size()) {
      out->push_back({path, std::to_string(e.size()) + " elements", std::to_string(a.size()) + " elements",
                      "a different length", "equal"});
      return;
    }
    for (std::size_t i = 0; i < e.size(); ++i)
      CompareGenericJson(e[i], a[i], path + "[" + std::to_string(i) + "]", o, out);
  } else {
    CompareEqual(e, a, path, out);
  }
}

Status CompareGraspDocuments(const nlohmann::json& e, const nlohmann::json& a, const CompareOptions& o,
                             Differences* out) {
  const auto& ge = e["grasps"];
  const nlohmann::json ga = Field(a, "grasps");
  if (!ge.is_array()) return InvalidInput("expected: grasps: expected a list");
  if (!ga.is_array()) return InvalidInput("actual: grasps: expected a list");
  CompareEqual(Field(e, "frame"), Field(a, "frame"), "frame", out);
  if (ge.size() != ga.size())
    out->push_back({"grasps", std::to_string(ge.size()) + " candidates", std::to_string(ga.size()) + " candidates",
                    "a different number of candidates", "equal"});
  for (std::size_t i = 0; i < std::min(ge.size(), ga.size()); ++i)
    SQ_RETURN_IF_ERROR(CompareCandidate(ge[i], ga[i], "grasps[" + std::to_string(i) + "]", o, out));
  const nlohmann::json be = Field(e, "best"), ba = Field(a, "best");
  CompareEqual(be, ba, "best", out);
  const auto best_hand = [](const nlohmann::json& doc, const nlohmann::json& best) {
    return best.is_number_integer() && best.get<long>() >= 0 && best.get<std::size_t>() < doc["grasps"].size()
               ? Field(doc["grasps"][best.get<std::size_t>()], "hand")
               : nlohmann::json();
  };
  CompareEqual(best_hand(e, be), best_hand(a, ba), "best.hand", out);
  if (e.contains("superquadric") || a.contains("superquadric")) {
    auto se = SuperquadricFromJson(Field(e, "superquadric"), "expected: superquadric");
    if (!se.ok()) return se.status();
    auto sa = SuperquadricFromJson(Field(a, "superquadric"), "actual: superquadric");
    if (!sa.ok()) return sa.status();
    CompareSolids({*se}, {*sa}, "superquadric", o, out);
  }
  return Status::Ok();
}

Status ComparePlaneDocuments(const nlohmann::json& e, const nlohmann::json& a, const CompareOptions& o,
                             Differences* out) {
  auto ce = JsonNumbers(e, "plane", 4, "expected");
  if (!ce.ok()) return ce.status();
  auto ca = JsonNumbers(a, "plane", 4, "actual");
  if (!ca.ok()) return ca.status();
  auto pe = PlaneFromCoefficients(Eigen::Vector4d(*ce));
  if (!pe.ok()) return pe.status().WithContext("expected: plane");
  auto pa = PlaneFromCoefficients(Eigen::Vector4d(*ca));
  if (!pa.ok()) return pa.status().WithContext("actual: plane");
  const double angle = std::acos(std::clamp(pe->normal.dot(pa->normal), -1.0, 1.0));
  if (angle > o.tolerance_rad)
    out->push_back({"plane.normal", fmt::Vector(pe->normal), fmt::Vector(pa->normal), "tilted by " + fmt::Degrees(angle),
                    fmt::Degrees(o.tolerance_rad)});
  const double shift = std::abs(pe->offset - pa->offset);
  if (shift > o.tolerance_m)
    out->push_back({"plane.offset", fmt::Number(pe->offset), fmt::Number(pa->offset), "moved " + fmt::Millimetres(shift),
                    fmt::Millimetres(o.tolerance_m)});
  // The rest of the document (sq-filter's counts and statistics) as generic fields.
  nlohmann::json re = e, ra = a;
  re.erase("plane");
  if (ra.is_object()) ra.erase("plane");
  CompareGenericJson(re, ra, "", o, out);
  return Status::Ok();
}

}  // namespace sq::compare_internal
