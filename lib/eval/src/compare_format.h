// Private to the compare files: how values and measured differences are written in a Difference.
#pragma once

#include <cstdio>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace sq::compare_format {

inline std::string Number(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

template <typename Derived>
std::string Vector(const Eigen::MatrixBase<Derived>& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + Number(v(i));
  return s + "]";
}

// A 3 x 3 matrix as its rows: [[r00, r01, r02], [...], [...]].
inline std::string Matrix(const Eigen::Matrix3d& m) {
  return "[" + Vector(m.row(0)) + ", " + Vector(m.row(1)) + ", " + Vector(m.row(2)) + "]";
}

inline std::string Millimetres(double m) {
  char b[40];
  std::snprintf(b, sizeof b, "%.3g mm", m * 1e3);
  return b;
}

inline std::string Degrees(double rad) {
  char b[40];
  std::snprintf(b, sizeof b, "%.3g deg", rad * 57.29577951308232);
  return b;
}

// A JSON value as one line (dumped compactly, long values cut).
inline std::string Json(const nlohmann::json& j) {
  std::string s = j.dump();
  return s.size() > 120 ? s.substr(0, 117) + "..." : s;
}

}  // namespace sq::compare_format
