// sq-eval compare: the kinds of document, clouds, text, and files (compare.h).
#include "sq/eval/compare.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "compare_format.h"
#include "compare_internal.h"
#include "sq/metrics/metrics.h"
#include "sq/io/cloud_io.h"
#include "sq/io/file_io.h"

namespace sq {
namespace {

namespace fmt = compare_format;
using compare_internal::Differences;

bool EndsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

std::vector<std::vector<std::string>> TokensByLine(const std::string& text) {
  std::vector<std::vector<std::string>> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    for (char& c : line)
      if (c == ',' || c == '|' || c == '(' || c == ')') c = ' ';
    std::istringstream words(line);
    lines.emplace_back();
    for (std::string w; words >> w;) lines.back().push_back(w);
  }
  return lines;
}

// The whole token as a number, or nothing.
bool ParseNumber(const std::string& token, double* value) {
  char* end = nullptr;
  *value = std::strtod(token.c_str(), &end);
  return end != token.c_str() && *end == '\0' && std::isfinite(*value);
}

// One unit of the last printed digit of a fixed-point number ("2.46" -> 0.01; "12" -> 1), 0 for
// numbers written with an exponent.
double LastDigitUnit(const std::string& token) {
  if (token.find_first_of("eE") != std::string::npos) return 0.0;
  const std::size_t dot = token.find('.');
  return dot == std::string::npos ? 1.0 : std::pow(10.0, -static_cast<double>(token.size() - dot - 1));
}

bool LooksLikeCloudFile(const std::string& bytes) {
  return bytes.rfind("# .PCD", 0) == 0 || bytes.rfind("VERSION", 0) == 0 || bytes.rfind("ply", 0) == 0;
}

std::vector<Eigen::Vector3d> FinitePoints(const PointCloud& c) {
  std::vector<Eigen::Vector3d> p;
  for (const auto& q : c.points)
    if (q.allFinite()) p.push_back(q);
  return p;
}

}  // namespace

const char* DocumentKindName(DocumentKind kind) {
  switch (kind) {
    case DocumentKind::kFit: return "fit";
    case DocumentKind::kGrasp: return "grasp";
    case DocumentKind::kPlane: return "plane";
    case DocumentKind::kCloud: return "cloud";
    case DocumentKind::kJson: return "json";
    case DocumentKind::kText: return "text";
  }
  return "json";
}

Status ValidateCompareOptions(const CompareOptions& o) {
  if (!(o.tolerance_m > 0.0) || !std::isfinite(o.tolerance_m)) return InvalidArgument("tolerance_m: expected > 0");
  if (!(o.tolerance_rad > 0.0) || !std::isfinite(o.tolerance_rad)) return InvalidArgument("tolerance_rad: expected > 0");
  if (!(o.tolerance_rel >= 0.0) || !std::isfinite(o.tolerance_rel)) return InvalidArgument("tolerance_rel: expected >= 0");
  if (o.surface_samples < 100) return InvalidArgument("surface_samples: expected >= 100");
  return Status::Ok();
}

Expected<CompareResult> CompareJsonDocuments(const nlohmann::json& e, const nlohmann::json& a,
                                             const CompareOptions& o) {
  SQ_RETURN_IF_ERROR(ValidateCompareOptions(o));
  CompareResult r;
  const bool object = e.is_object();
  if (object && e.contains("grasps")) {
    r.kind = DocumentKind::kGrasp;
    SQ_RETURN_IF_ERROR(compare_internal::CompareGraspDocuments(e, a, o, &r.differences));
  } else if (object && (e.contains("superquadric") || e.contains("parts"))) {
    r.kind = DocumentKind::kFit;
    SQ_RETURN_IF_ERROR(compare_internal::CompareFitDocuments(e, a, o, &r.differences));
  } else if (object && e.contains("plane")) {
    r.kind = DocumentKind::kPlane;
    SQ_RETURN_IF_ERROR(compare_internal::ComparePlaneDocuments(e, a, o, &r.differences));
  } else {
    r.kind = DocumentKind::kJson;
    compare_internal::CompareGenericJson(e, a, "", o, &r.differences);
  }
  return r;
}

CompareResult CompareClouds(const PointCloud& expected, const PointCloud& actual, const CompareOptions& o) {
  CompareResult r;
  r.kind = DocumentKind::kCloud;
  const auto e = FinitePoints(expected), a = FinitePoints(actual);
  if (!compare_internal::NumbersClose(static_cast<double>(e.size()), static_cast<double>(a.size()), o.tolerance_rel))
    r.differences.push_back({"points", std::to_string(e.size()), std::to_string(a.size()), "a different number of finite points",
                             "relative " + fmt::Number(o.tolerance_rel)});
  if (e.empty() != a.empty()) {
    r.differences.push_back({"points", e.empty() ? "none" : "some", a.empty() ? "none" : "some", "one cloud is empty", "both or neither"});
  } else if (!e.empty()) {
    const ChamferDistance d = Chamfer(e, a);
    if (d.symmetric > o.tolerance_m)
      r.differences.push_back({"points", "", "",
                               "mean nearest-point distance " + fmt::Millimetres(d.symmetric) + " (expected to actual " +
                                   fmt::Millimetres(d.a_to_b_mean) + ", actual to expected " + fmt::Millimetres(d.b_to_a_mean) + ")",
                               fmt::Millimetres(o.tolerance_m)});
  }
  return r;
}

CompareResult CompareTexts(const std::string& expected, const std::string& actual, const CompareOptions& o) {
  CompareResult r;
  r.kind = DocumentKind::kText;
  const auto e = TokensByLine(expected), a = TokensByLine(actual);
  if (e.size() != a.size())
    r.differences.push_back({"lines", std::to_string(e.size()), std::to_string(a.size()), "a different number of lines", "equal"});
  for (std::size_t i = 0; i < std::min(e.size(), a.size()); ++i) {
    const std::string line = "line " + std::to_string(i + 1);
    if (e[i].size() != a[i].size()) {
      r.differences.push_back({line, std::to_string(e[i].size()) + " tokens", std::to_string(a[i].size()) + " tokens",
                               "a different number of tokens", "equal"});
      continue;
    }
    for (std::size_t k = 0; k < e[i].size(); ++k) {
      double x = 0.0, y = 0.0;
      const bool numbers = ParseNumber(e[i][k], &x) && ParseNumber(a[i][k], &y);
      const bool same = numbers ? std::abs(x - y) <= std::max(LastDigitUnit(e[i][k]) * (1.0 + 1e-9), 1e-9 + o.tolerance_rel * std::max(std::abs(x), std::abs(y)))
                                : e[i][k] == a[i][k];
      if (!same)
        r.differences.push_back({line + ", token " + std::to_string(k + 1), e[i][k], a[i][k], "differs",
                                 numbers ? "relative " + fmt::Number(o.tolerance_rel) + " or the last digit" : "equal"});
    }
  }
  return r;
}

Expected<CompareResult> CompareFiles(const std::string& expected_path, const std::string& actual_path,
                                     const CompareOptions& o) {
  SQ_RETURN_IF_ERROR(ValidateCompareOptions(o));
  auto eb = ReadFileBytes(expected_path);
  if (!eb.ok()) return eb.status();
  auto ab = ReadFileBytes(actual_path);
  if (!ab.ok()) return ab.status();
  const std::string en = DisplayName(expected_path), an = DisplayName(actual_path);

  const auto ej = nlohmann::json::parse(*eb, nullptr, false);
  if (!ej.is_discarded()) {
    const auto aj = nlohmann::json::parse(*ab, nullptr, false);
    if (aj.is_discarded()) return InvalidInput(an + ": not a JSON document, while " + en + " is one");
    auto r = CompareJsonDocuments(ej, aj, o);
    if (!r.ok()) return r.status().WithContext(en + " vs " + an);
    return r;
  }
  const bool text_by_name = EndsWith(expected_path, ".csv") || EndsWith(expected_path, ".md");
  if (!text_by_name) {
    CloudReadOptions read;
    read.keep_non_finite = true;
    auto ec = ParseCloud(*eb, en, read);
    if (ec.ok()) {
      auto ac = ParseCloud(*ab, an, read);
      if (!ac.ok()) return ac.status().WithContext("while " + en + " is a point cloud");
      return CompareClouds(ec->cloud, ac->cloud, o);
    }
    if (LooksLikeCloudFile(*eb)) return ec.status();
  }
  return CompareTexts(*eb, *ab, o);
}

}  // namespace sq
