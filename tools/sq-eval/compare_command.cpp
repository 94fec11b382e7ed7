// sq-eval compare EXPECTED ACTUAL: the semantic comparison of two of the toolkit's documents
// (sq/eval/compare.h), for golden outputs in CI.
#include "compare_command.h"

#include <cmath>
#include <iostream>

#include "cli.h"
#include "sq/eval/compare.h"
#include "sq/io/file_io.h"

namespace sq::cli {

int RunCompare(int argc, char** argv) {
  OptionTable t({"sq-eval compare", "[options] EXPECTED ACTUAL",
                 "Compares two documents of the toolkit by what they mean, within tolerances, and prints every "
                 "difference (field path, expected, actual, what was measured, the tolerance) on stdout. Fitted "
                 "models (sq-fit, also --parts) compare as solids: the same solid written with its axes permuted or "
                 "its frame turned by a symmetry is equal. Grasps (sq-grasp): per candidate the hand, palm position "
                 "and orientation, pregrasp position, feasible and reachable, and the chosen hand. Planes: normal "
                 "angle and offset. Point clouds (PCD, PLY, text): point counts and the mean nearest-point distance. "
                 "Other JSON (scores, truth): numbers within --tolerance-rel, fields ending in _ms (timings) "
                 "skipped. Other text (CSV, Markdown): token by token. The kind is read from EXPECTED's content. "
                 "Exit 0 when they match, 6 when they differ.",
                 "sq-eval compare tests/golden/chain/sq-fit/fit_ceres.json fit.json\n"
                 "sq-fit cloud.pcd | sq-eval compare --tolerance-mm 2 golden_fit.json -"});
  CompareOptions o;
  double tolerance_mm = o.tolerance_m * 1e3, tolerance_deg = o.tolerance_rad * 180.0 / M_PI;
  t.Double("tolerance-mm", 0, "MM", "distances: solids, positions, plane offsets, clouds' mean distance [mm]",
           &tolerance_mm, 1e-9);
  t.Double("tolerance-deg", 0, "DEG", "angles: hand orientations, plane normals [deg]", &tolerance_deg, 1e-9, 180.0);
  t.Double("tolerance-rel", 0, "R", "other numbers and point counts, relative: |a - b| <= 1e-9 + R max(|a|, |b|)",
           &o.tolerance_rel, 0.0);
  t.Size("samples", 0, "N", "surface points per solid for the solid distance", &o.surface_samples, 100, 10'000'000);
  auto parsed = t.Parse(argc, argv, 2);
  if (parsed.exit_now) return parsed.exit_code;
  if (parsed.positional.size() != 2) return Fail(InvalidArgument("expected two files, EXPECTED and ACTUAL"));
  if (parsed.positional[0] == "-" && parsed.positional[1] == "-")
    return Fail(InvalidArgument("only one of EXPECTED and ACTUAL can be stdin"));
  o.tolerance_m = tolerance_mm * 1e-3;
  o.tolerance_rad = tolerance_deg * M_PI / 180.0;
  const std::string& expected = parsed.positional[0];
  const std::string& actual = parsed.positional[1];
  auto result = CompareFiles(expected, actual, o);
  if (!result.ok()) return Fail(result.status());
  const std::string what = DisplayName(expected) + " and " + DisplayName(actual) + " (" + DocumentKindName(result->kind) + ")";
  if (result->equal()) {
    Info(what + " match");
    return kExitOk;
  }
  for (const auto& d : result->differences) {
    std::cout << d.path << ":";
    if (!d.expected.empty() || !d.actual.empty()) std::cout << " expected " << d.expected << ", actual " << d.actual << ";";
    std::cout << " " << d.measured << " (tolerance " << d.tolerance << ")\n";
  }
  std::cout.flush();
  Info(what + " differ: " + std::to_string(result->differences.size()) + " difference" +
       (result->differences.size() == 1 ? "" : "s"));
  return kExitDiffer;
}

}  // namespace sq::cli
