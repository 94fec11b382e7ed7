// Aggregating many score files (sq-eval score) into one CSV row each, per-group summaries
// (object x solver), and a Markdown report with the paper's Tables II/III beside ours.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sq/core/status.h"

namespace sq {

// One scored scene and solver, flattened. Times in ms, lengths in m.
struct EvalRow {
  std::string scene, object, solver;
  std::string fit_status;
  double fit_time_ms = 0.0;
  double chamfer_m = 0.0, iou = 0.0, size_error_max_m = 0.0, center_error_m = 0.0;
  bool has_grasp = false;
  std::string grasp_hand;            // the chosen candidate's hand
  double grasp_time_ms = 0.0;        // the chosen candidate's time (one hand)
  double grasp_time_all_ms = 0.0;    // summed over the candidates (both hands)
  bool grasp_passed = false;
  int candidates = 0, candidates_passed = 0;
  double offset_m = 0.0, clearance_m = 0.0, width_m = 0.0;
  std::vector<std::string> reasons;  // failed checks of the chosen candidate ("centred", ...)
  // The line's `simulation` block (sq-eval simulate, batch --simulate): the chosen grasp's trial.
  bool has_simulation = false;
  bool sim_success = false;
  std::string sim_outcome;
  double sim_lift_m = 0.0, sim_slip_m = 0.0;
};

Expected<EvalRow> EvalRowFromJson(const nlohmann::json& score, const std::string& context);

// Header plus one line per row; fields with commas are quoted.
std::string EncodeCsv(const std::vector<EvalRow>& rows);

// Quantile q in [0, 1] by linear interpolation between order statistics; NaN for no values.
double Quantile(std::vector<double> values, double q);

struct GroupSummary {
  std::string object, solver;
  int scenes = 0;
  int fits_ok = 0;  // status not reporting a failure
  double fit_time_median_ms = 0, fit_time_p90_ms = 0;
  double chamfer_median_m = 0, chamfer_p90_m = 0, iou_median = 0;
  double size_error_median_m = 0, center_error_median_m = 0;
  int grasps = 0, grasps_passed = 0;
  double grasp_time_median_ms = 0, grasp_time_p90_ms = 0, grasp_time_all_median_ms = 0;
  std::map<std::string, int> failed_checks;  // check name -> count over the group
};

// One summary per (object, solver), in sorted order, then one per solver over all objects
// (object "all").
std::vector<GroupSummary> Summarise(const std::vector<EvalRow>& rows);

struct ReportOptions {
  std::string title = "sq-eval report";
  // Image files (relative to the report) to embed, with captions.
  std::vector<std::pair<std::string, std::string>> images;
  // Free text placed under the title (how it was produced).
  std::string preamble;
  bool paper_comparison = true;  // add the Tables II/III comparison
  std::string sections;          // Markdown placed after the tables, before the images (SimulationReport)
};
std::string MarkdownReport(const std::vector<GroupSummary>& groups, const ReportOptions& options);

// The physics judge beside the geometric checks, from the rows with a `simulation` block: per object
// and solver the trials, the share lifted and the share passing the checks, then every row where the
// two disagree. Empty when no row has a simulation.
std::string SimulationReport(const std::vector<EvalRow>& rows);

}  // namespace sq
