#include "sq/grasp/yaml_fields.h"

#include <cmath>

#include <yaml-cpp/yaml.h>

#include "sq/io/file_io.h"

namespace sq::yaml {

Expected<double> Number(const YAML::Node& n, const std::string& path) {
  if (!n || !n.IsScalar()) return InvalidInput(path + ": expected a number");
  double v;
  if (!YAML::convert<double>::decode(n, v) || !std::isfinite(v))
    return InvalidInput(path + ": expected a finite number, got '" + n.Scalar() + "'");
  return v;
}

Expected<double> Positive(const YAML::Node& n, const std::string& path) {
  auto v = Number(n, path);
  if (!v.ok()) return v;
  if (*v <= 0.0) return InvalidInput(path + ": expected > 0");
  return v;
}

Expected<Eigen::VectorXd> Numbers(const YAML::Node& n, int count, const std::string& path) {
  if (!n || !n.IsSequence() || (count > 0 && static_cast<int>(n.size()) != count) || n.size() == 0)
    return InvalidInput(path + ": expected " + (count > 0 ? std::to_string(count) : std::string("a list of")) + " numbers");
  Eigen::VectorXd v(static_cast<Eigen::Index>(n.size()));
  for (std::size_t i = 0; i < n.size(); ++i) {
    auto x = Number(n[i], path + "[" + std::to_string(i) + "]");
    if (!x.ok()) return x.status();
    v[static_cast<Eigen::Index>(i)] = *x;
  }
  return v;
}

Expected<Vector3d> Vector(const YAML::Node& n, const std::string& path) {
  auto v = Numbers(n, 3, path);
  if (!v.ok()) return v.status();
  return Vector3d(*v);
}

Expected<Vector3d> UnitVector(const YAML::Node& n, const std::string& path) {
  auto v = Vector(n, path);
  if (!v.ok()) return v;
  if (v->norm() < 1e-9) return InvalidInput(path + ": expected a non-zero direction");
  return Vector3d(v->normalized());
}

Status ParseYaml(const std::string& text, const std::string& source, const std::function<Status(const YAML::Node&)>& parse) {
  try {
    Status st = parse(YAML::Load(text));
    if (!st.ok()) return st.WithContext(source);
  } catch (const YAML::ParserException& e) {
    return InvalidInput(source + ": YAML syntax error at line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  } catch (const YAML::Exception& e) {
    return InvalidInput(source + ": " + e.what());
  }
  return Status::Ok();
}

Status ParseYamlFile(const std::string& path, const std::function<Status(const YAML::Node&)>& parse) {
  auto bytes = ReadFileBytes(path, std::size_t(16) << 20);
  if (!bytes.ok()) return bytes.status();
  return ParseYaml(*bytes, DisplayName(path), parse);
}

}  // namespace sq::yaml
