// Reading the fields of a robot file (YAML): the grasp module's robot description (robot.h) and the
// simulated hand (sq/grasp/hand_model.h) read the same file with these. Every failure is an
// InvalidInput naming the field path ("hands.right.points"); yaml-cpp's exceptions do not escape.
#pragma once

#include <functional>
#include <string>

#include "sq/core/geometry.h"
#include "sq/core/status.h"

namespace YAML {
class Node;
}

namespace sq::yaml {

// Robot files give angles in degrees; radians per degree.
inline constexpr double kDeg = 3.14159265358979323846 / 180.0;

// A finite number.
Expected<double> Number(const YAML::Node& n, const std::string& path);
// A number > 0.
Expected<double> Positive(const YAML::Node& n, const std::string& path);
// A list of exactly `count` numbers; count 0: a list of one or more.
Expected<Eigen::VectorXd> Numbers(const YAML::Node& n, int count, const std::string& path);
Expected<Vector3d> Vector(const YAML::Node& n, const std::string& path);
// A non-zero vector of 3 numbers, normalised.
Expected<Vector3d> UnitVector(const YAML::Node& n, const std::string& path);

// Loads `text` and calls `parse` on its root; `parse`'s error, a syntax error (with its line) or
// any yaml-cpp exception is returned as an error prefixed with `source` ("robot/icub.yaml: ...").
Status ParseYaml(const std::string& text, const std::string& source, const std::function<Status(const YAML::Node&)>& parse);
// The file's bytes (at most 16 MiB) through ParseYaml, `source` its display name.
Status ParseYamlFile(const std::string& path, const std::function<Status(const YAML::Node&)>& parse);

}  // namespace sq::yaml
