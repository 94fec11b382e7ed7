// Semantic comparison of two of the toolkit's documents, for golden-output regression (`sq-eval
// compare`, tests/golden) and for users who keep the toolkit's outputs in their own CI.
//
// Each kind of document is compared by what it means physically, with tolerances in metres,
// radians and relative units:
//   - a fitted model (sq-fit: "superquadric", or "parts" with --parts): by the distance between the
//     two solids, so that the same solid written with its axes permuted, its frame turned by a
//     symmetry or its exponents swapped to match compares equal (SolidDistance below). When the
//     solids differ, the centre, the semi-axes matched by direction, the axes' angles and the
//     exponents are reported as well, to say what moved. Also compared: the part count and
//     fit.solver. Not compared: the solver's diagnostics (status, cost, iterations, timings).
//   - a grasp (sq-grasp: "grasps"): the candidate count, and per candidate the hand, the palm
//     position and orientation (the angle of R_expected^T R_actual), the pregrasp position, the
//     flags feasible and reachability.reachable; the chosen candidate ("best") and its hand; the
//     object model as a solid.
//   - a support plane ({"plane": [a, b, c, d]}): the angle between the normals and the offset.
//   - a point cloud (PCD, PLY, text): the point counts (within tolerance_rel) and the symmetric
//     mean nearest-neighbour distance between the finite points.
//   - any other JSON (scores, truth, statistics): the same fields, strings and booleans equal,
//     numbers within tolerance_rel, fields ending in "_ms" (timings) skipped.
//   - any other text (CSV, Markdown): token by token, numbers within tolerance_rel or one unit of
//     the last printed digit.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sq/core/cloud.h"
#include "sq/core/status.h"
#include "sq/core/superquadric.h"

namespace sq {

struct CompareOptions {
  // Distances: solids, positions, plane offsets and the clouds' mean distance [m], > 0.
  // Default 1 mm.
  double tolerance_m = 0.001;
  // Angles: hand orientations and plane normals [rad], > 0. Default 1 degree.
  double tolerance_rad = 0.017453292519943295;
  // Other numbers, relative: |a - b| <= 1e-9 + tolerance_rel max(|a|, |b|); also point counts.
  // >= 0. Default 1e-6.
  double tolerance_rel = 1e-6;
  // Surface points drawn on each solid for the solid distance (>= 100). Default 4000: the
  // distance is measured from points on one surface to the other surface, not between samples of
  // both, so it has no sampling floor (the same solid gives 0 whatever the count).
  std::size_t surface_samples = 4000;
  std::uint64_t seed = 1;  // of those draws
};

// Ok when every field is in its documented range (kInvalidArgument naming the field otherwise).
Status ValidateCompareOptions(const CompareOptions& options);

enum class DocumentKind { kFit, kGrasp, kPlane, kCloud, kJson, kText };
const char* DocumentKindName(DocumentKind kind);  // "fit", "grasp", "plane", "cloud", "json", "text"

// One difference beyond tolerance: where (a JSON field path such as "grasps[1].position", or
// "line 3, token 2" in text), the two values as text, the tolerance and what was measured.
struct Difference {
  std::string path;
  std::string expected;
  std::string actual;
  std::string measured;   // e.g. "moved 3.0 mm", "differs by 2.0 deg"
  std::string tolerance;  // e.g. "1 mm"
};

struct CompareResult {
  DocumentKind kind = DocumentKind::kJson;
  std::vector<Difference> differences;
  bool equal() const { return differences.empty(); }
};

// Distances between two solids given as unions of superquadrics: from `samples` points uniform by
// area on each surface to the nearest part's surface of the other, to first order (the distance
// along the ray from that part's centre times the cosine with the surface normal: exact for
// points on the surface, close for points within a few millimetres of it), taken both ways: the
// largest (a Hausdorff estimate) and the mean [m].
struct SolidDistance {
  double max_m = 0.0;
  double mean_m = 0.0;
};
SolidDistance MeasureSolidDistance(const std::vector<Superquadric>& a, const std::vector<Superquadric>& b,
                                   std::size_t samples, std::uint64_t seed);

// JSON documents: the kind is read from the expected one ("grasps" -> grasp, "superquadric" or
// "parts" -> fit, "plane" -> plane, else generic). kInvalidInput when a document of a known kind
// is malformed (a superquadric that does not validate, a plane of the wrong length).
Expected<CompareResult> CompareJsonDocuments(const nlohmann::json& expected, const nlohmann::json& actual,
                                             const CompareOptions& options);
CompareResult CompareClouds(const PointCloud& expected, const PointCloud& actual, const CompareOptions& options);
CompareResult CompareTexts(const std::string& expected, const std::string& actual, const CompareOptions& options);

// Two files ("-" = stdin for one of them), recognised by content: JSON, then a cloud (PCD header,
// PLY magic, or numeric x y z lines) unless the name ends in .csv or .md, else text. kInvalidInput
// naming the file when one cannot be read or parsed as the kind the other one is.
Expected<CompareResult> CompareFiles(const std::string& expected_path, const std::string& actual_path,
                                     const CompareOptions& options);

}  // namespace sq
