// Distribution plots for the evaluation report, drawn with OpenCV into PNG bytes: one horizontal
// box plot per series (box = quartiles, whiskers = 10th and 90th percentiles, a bar at the median,
// every value as a dot), on a shared linear or logarithmic axis.
#pragma once

#include <string>
#include <vector>

#include "sq/core/status.h"

namespace sq {

struct PlotSeries {
  std::string label;
  std::vector<double> values;  // non-finite values are ignored
};

struct BoxPlotOptions {
  std::string title;
  std::string axis_label;  // with its unit, e.g. "Chamfer distance [mm]"
  bool log_scale = false;  // values <= 0 are ignored on a log axis
  int width_px = 900;      // >= 300
  int row_height_px = 26;  // per series, >= 10
};

// kInvalidArgument when there is nothing to plot.
Expected<std::string> BoxPlotPng(const std::vector<PlotSeries>& series, const BoxPlotOptions& options);

}  // namespace sq
