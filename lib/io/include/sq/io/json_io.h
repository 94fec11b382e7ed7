// The JSON documents of docs/design.md (field names are a contract): the superquadric block, the
// support plane, and reading/writing JSON files with messages that name the file and the field.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sq/core/plane.h"
#include "sq/core/status.h"
#include "sq/core/superquadric.h"

namespace sq {

// {"size", "epsilon", "center", "rotation" (object axes as columns), "quaternion_xyzw", "rpy"}.
nlohmann::json SuperquadricToJson(const Superquadric& sq);
// Reads the block back. The rotation comes from "rotation" if present, else "quaternion_xyzw", else
// "rpy" (else identity). Values are validated (ValidateSuperquadric); `context` prefixes messages,
// e.g. "fit.json: superquadric".
Expected<Superquadric> SuperquadricFromJson(const nlohmann::json& j, const std::string& context);

// The parts of a fitted-model document (docs/design.md): the "parts" list (each entry
// {"superquadric": {...}, ...} or a bare block) when it is present and not empty, else the single
// "superquadric" block, else the document read as a bare block. `context` prefixes messages.
Expected<std::vector<Superquadric>> ModelPartsFromJson(const nlohmann::json& doc, const std::string& context);

// {"plane": [a, b, c, d]}.
nlohmann::json PlaneToJson(const Plane& plane);
// Accepts {"plane": [a, b, c, d]} or a bare [a, b, c, d].
Expected<Plane> PlaneFromJson(const nlohmann::json& j, const std::string& context);

// Parses a JSON file ("-" = stdin); syntax errors give the byte position.
Expected<nlohmann::json> ReadJsonFile(const std::string& path);
Expected<nlohmann::json> ParseJson(const std::string& text, const std::string& name);
// Pretty-printed (2 spaces) plus a newline, written atomically ("-" = stdout).
Status WriteJsonFile(const nlohmann::json& j, const std::string& path);

// Helpers for reading numeric arrays with precise messages ("ctx.size: expected 3 numbers").
Expected<Eigen::VectorXd> JsonNumbers(const nlohmann::json& j, const std::string& key, int count,
                                      const std::string& context);
Expected<Eigen::Matrix3d> JsonMatrix3(const nlohmann::json& j, const std::string& key, const std::string& context);

// Eigen to JSON arrays.
template <typename Derived>
nlohmann::json ToJsonArray(const Eigen::MatrixBase<Derived>& m) {
  // A vector becomes a flat array; a matrix a list of rows.
  nlohmann::json a = nlohmann::json::array();
  if (m.cols() == 1 || m.rows() == 1) {
    for (Eigen::Index i = 0; i < m.size(); ++i) a.push_back(static_cast<double>(m.derived().coeff(i)));
  } else {
    for (Eigen::Index r = 0; r < m.rows(); ++r) {
      nlohmann::json row = nlohmann::json::array();
      for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(static_cast<double>(m(r, c)));
      a.push_back(row);
    }
  }
  return a;
}

}  // namespace sq
