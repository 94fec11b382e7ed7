// Private to the compare files: the comparisons of each kind of document (compare.h), on parsed
// JSON, appending to a list of differences.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sq/core/status.h"
#include "sq/core/superquadric.h"
#include "sq/eval/compare.h"

namespace sq::compare_internal {

using Differences = std::vector<Difference>;

// Two solids (unions of superquadrics) at field `path`: a difference when their distance exceeds
// tolerance_m, followed by what explains it (centre, matched semi-axes, axes' angles, exponents)
// when both are single superquadrics.
void CompareSolids(const std::vector<Superquadric>& expected, const std::vector<Superquadric>& actual,
                   const std::string& path, const CompareOptions& options, Differences* out);

// Fields present in both documents compared value by value (see compare.h), missing or new ones
// reported; fields ending in "_ms" skipped.
void CompareGenericJson(const nlohmann::json& expected, const nlohmann::json& actual, const std::string& path,
                        const CompareOptions& options, Differences* out);

Status CompareFitDocuments(const nlohmann::json& expected, const nlohmann::json& actual, const CompareOptions& options,
                           Differences* out);
Status CompareGraspDocuments(const nlohmann::json& expected, const nlohmann::json& actual,
                             const CompareOptions& options, Differences* out);
Status ComparePlaneDocuments(const nlohmann::json& expected, const nlohmann::json& actual,
                             const CompareOptions& options, Differences* out);

// |a - b| <= 1e-9 + tolerance_rel max(|a|, |b|).
bool NumbersClose(double a, double b, double tolerance_rel);

}  // namespace sq::compare_internal
