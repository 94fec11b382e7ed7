#include "sq/io/json_io.h"

#include <cmath>

#include "sq/core/geometry.h"
#include "sq/io/file_io.h"

namespace sq {

Expected<Eigen::VectorXd> JsonNumbers(const nlohmann::json& j, const std::string& key, int count,
                                      const std::string& context) {
  const std::string where = context + "." + key;
  if (!j.is_object() || !j.contains(key)) return InvalidInput(where + ": missing");
  const auto& a = j.at(key);
  if (!a.is_array() || static_cast<int>(a.size()) != count)
    return InvalidInput(where + ": expected " + std::to_string(count) + " numbers");
  Eigen::VectorXd v(count);
  for (int i = 0; i < count; ++i) {
    if (!a[i].is_number()) return InvalidInput(where + "[" + std::to_string(i) + "]: expected a number");
    v[i] = a[i].get<double>();
    if (!std::isfinite(v[i])) return InvalidInput(where + "[" + std::to_string(i) + "]: not finite");
  }
  return v;
}

Expected<Eigen::Matrix3d> JsonMatrix3(const nlohmann::json& j, const std::string& key, const std::string& context) {
  const std::string where = context + "." + key;
  if (!j.is_object() || !j.contains(key)) return InvalidInput(where + ": missing");
  const auto& a = j.at(key);
  if (!a.is_array() || a.size() != 3) return InvalidInput(where + ": expected 3 rows of 3 numbers");
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r) {
    if (!a[r].is_array() || a[r].size() != 3)
      return InvalidInput(where + "[" + std::to_string(r) + "]: expected a row of 3 numbers");
    for (int c = 0; c < 3; ++c) {
      if (!a[r][c].is_number() || !std::isfinite(a[r][c].get<double>()))
        return InvalidInput(where + "[" + std::to_string(r) + "][" + std::to_string(c) + "]: expected a finite number");
      m(r, c) = a[r][c].get<double>();
    }
  }
  return m;
}

nlohmann::json SuperquadricToJson(const Superquadric& s) {
  nlohmann::json j;
  j["size"] = ToJsonArray(s.size);
  j["epsilon"] = ToJsonArray(s.epsilon);
  j["center"] = ToJsonArray(s.center);
  j["rotation"] = ToJsonArray(s.rotation);
  j["quaternion_xyzw"] = ToJsonArray(QuaternionXyzwFromRotation(s.rotation));
  j["rpy"] = ToJsonArray(RpyFromRotation(s.rotation));
  return j;
}

Expected<Superquadric> SuperquadricFromJson(const nlohmann::json& j, const std::string& context) {
  if (!j.is_object()) return InvalidInput(context + ": expected an object");
  Superquadric s;
  auto size = JsonNumbers(j, "size", 3, context);
  if (!size.ok()) return size.status();
  auto eps = JsonNumbers(j, "epsilon", 2, context);
  if (!eps.ok()) return eps.status();
  auto center = JsonNumbers(j, "center", 3, context);
  if (!center.ok()) return center.status();
  s.size = *size;
  s.epsilon = *eps;
  s.center = *center;
  if (j.contains("rotation")) {
    auto r = JsonMatrix3(j, "rotation", context);
    if (!r.ok()) return r.status();
    if (!IsRotation(*r, 1e-4)) return InvalidInput(context + ".rotation: not a rotation matrix (orthonormal, det +1)");
    s.rotation = NearestRotation(*r);
  } else if (j.contains("quaternion_xyzw")) {
    auto q = JsonNumbers(j, "quaternion_xyzw", 4, context);
    if (!q.ok()) return q.status();
    if (q->norm() < 1e-9) return InvalidInput(context + ".quaternion_xyzw: zero quaternion");
    s.rotation = RotationFromQuaternionXyzw(Vector4d(*q));
  } else if (j.contains("rpy")) {
    auto rpy = JsonNumbers(j, "rpy", 3, context);
    if (!rpy.ok()) return rpy.status();
    s.rotation = RotationFromRpy(Vector3d(*rpy));
  }
  SQ_RETURN_IF_ERROR(ValidateSuperquadric(s).WithContext(context));
  return s;
}

nlohmann::json PlaneToJson(const Plane& plane) { return {{"plane", ToJsonArray(plane.Coefficients())}}; }

Expected<Plane> PlaneFromJson(const nlohmann::json& j, const std::string& context) {
  Eigen::Vector4d abcd;
  if (j.is_object()) {
    auto v = JsonNumbers(j, "plane", 4, context);
    if (!v.ok()) return v.status();
    abcd = *v;
  } else {
    auto v = JsonNumbers(nlohmann::json{{"plane", j}}, "plane", 4, context);
    if (!v.ok()) return v.status();
    abcd = *v;
  }
  auto plane = PlaneFromCoefficients(abcd);
  if (!plane.ok()) return plane.status().WithContext(context);
  return plane;
}

Expected<nlohmann::json> ParseJson(const std::string& text, const std::string& name) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    return InvalidInput(name + ": not valid JSON (at byte " + std::to_string(e.byte) + ")");
  } catch (const nlohmann::json::exception& e) {  // e.g. a number too large for a double
    return InvalidInput(name + ": not usable JSON: " + e.what());
  }
}

Expected<nlohmann::json> ReadJsonFile(const std::string& path) {
  auto bytes = ReadFileBytes(path, std::size_t(1) << 30);
  if (!bytes.ok()) return bytes.status();
  if (bytes->find_first_not_of(" \t\r\n") == std::string::npos)
    return InvalidInput(DisplayName(path) + ": empty input, expected a JSON document");
  return ParseJson(*bytes, DisplayName(path));
}

Status WriteJsonFile(const nlohmann::json& j, const std::string& path) {
  std::string text;
  try {
    text = j.dump(2) + "\n";
  } catch (const nlohmann::json::exception& e) {
    return Internal(std::string("cannot encode JSON: ") + e.what());
  }
  return WriteFileAtomically(path, text);
}

Expected<std::vector<Superquadric>> ModelPartsFromJson(const nlohmann::json& doc, const std::string& context) {
  std::vector<Superquadric> parts;
  if (doc.is_object() && doc.contains("parts")) {
    const nlohmann::json& list = doc["parts"];
    if (!list.is_array()) return InvalidInput(context + ": parts: expected a list of {\"superquadric\": {...}}");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string where = context + ": parts[" + std::to_string(i) + "]";
      const nlohmann::json& entry = list[i];
      const bool wrapped = entry.is_object() && entry.contains("superquadric");
      auto s = SuperquadricFromJson(wrapped ? entry["superquadric"] : entry, wrapped ? where + ": superquadric" : where);
      if (!s.ok()) return s.status();
      parts.push_back(*s);
    }
    if (!parts.empty()) return parts;
  }
  const bool wrapped = doc.is_object() && doc.contains("superquadric");
  auto s = SuperquadricFromJson(wrapped ? doc["superquadric"] : doc, wrapped ? context + ": superquadric" : context);
  if (!s.ok()) return s.status();
  parts.push_back(*s);
  return parts;
}

}  // namespace sq
