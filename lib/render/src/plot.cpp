#include "sq/render/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "sq/eval/aggregate.h"
#include "render_png.h"

namespace sq {

Expected<std::string> BoxPlotPng(const std::vector<PlotSeries>& series, const BoxPlotOptions& o) {
  if (o.width_px < 300 || o.row_height_px < 10) return InvalidArgument("plot too small");
  double lo = 1e300, hi = -1e300;
  for (const auto& s : series)
    for (double v : s.values) {
      if (!std::isfinite(v) || (o.log_scale && v <= 0.0)) continue;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  if (lo > hi) return InvalidArgument("no finite values to plot" + std::string(o.log_scale ? " on a log axis" : ""));
  auto axis = [&](double v) { return o.log_scale ? std::log10(v) : v; };
  double a0 = axis(lo), a1 = axis(hi);
  if (o.log_scale) {
    a0 = std::floor(a0);
    a1 = std::ceil(a1);
  }
  if (a1 - a0 < 1e-12) {
    a0 -= 0.5;
    a1 += 0.5;
  } else if (!o.log_scale) {
    a0 = std::min(0.0, a0);
    a1 += 0.05 * (a1 - a0);
  }
  const int left = 200, right = 30, top = 40, bottom = 50;
  const int rows = static_cast<int>(series.size());
  const int height = top + bottom + rows * o.row_height_px;
  cv::Mat img(height, o.width_px, CV_8UC3, cv::Scalar(255, 255, 255));
  const int plot_w = o.width_px - left - right;
  auto x_of = [&](double v) { return left + static_cast<int>(std::lround((axis(v) - a0) / (a1 - a0) * plot_w)); };
  const cv::Scalar black(0, 0, 0), grey(200, 200, 200), blue(180, 90, 30), red(40, 40, 200);
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  // Grid and tick labels.
  const int ticks = o.log_scale ? static_cast<int>(a1 - a0) : 5;
  for (int t = 0; t <= ticks; ++t) {
    const double a = a0 + (a1 - a0) * t / ticks;
    const int x = left + static_cast<int>(std::lround((a - a0) / (a1 - a0) * plot_w));
    cv::line(img, {x, top}, {x, height - bottom}, grey, 1);
    char label[32];
    std::snprintf(label, sizeof label, "%.3g", o.log_scale ? std::pow(10.0, a) : a);
    cv::putText(img, label, {x - 15, height - bottom + 18}, font, 0.4, black, 1, cv::LINE_AA);
  }
  cv::putText(img, o.title, {left, 25}, font, 0.55, black, 1, cv::LINE_AA);
  cv::putText(img, o.axis_label, {left + plot_w / 2 - 80, height - 12}, font, 0.45, black, 1, cv::LINE_AA);
  for (int r = 0; r < rows; ++r) {
    const auto& s = series[r];
    const int y = top + r * o.row_height_px + o.row_height_px / 2;
    cv::putText(img, s.label, {8, y + 4}, font, 0.4, black, 1, cv::LINE_AA);
    std::vector<double> v;
    for (double x : s.values)
      if (std::isfinite(x) && !(o.log_scale && x <= 0.0)) v.push_back(x);
    if (v.empty()) continue;
    const int half = o.row_height_px / 3;
    const int x10 = x_of(Quantile(v, 0.1)), x25 = x_of(Quantile(v, 0.25)), x50 = x_of(Quantile(v, 0.5)),
              x75 = x_of(Quantile(v, 0.75)), x90 = x_of(Quantile(v, 0.9));
    cv::line(img, {x10, y}, {x25, y}, black, 1);
    cv::line(img, {x75, y}, {x90, y}, black, 1);
    cv::rectangle(img, {x25, y - half}, {std::max(x75, x25 + 1), y + half}, blue, 1);
    // Dots, spread vertically by a fixed pattern (deterministic pictures).
    for (std::size_t i = 0; i < v.size(); ++i) {
      const int dy = static_cast<int>((i * 7919) % (2 * half + 1)) - half;
      cv::circle(img, {x_of(v[i]), y + dy}, 2, cv::Scalar(150, 150, 150), cv::FILLED, cv::LINE_AA);
    }
    cv::line(img, {x50, y - half}, {x50, y + half}, red, 2);
  }
  return internal::EncodeMatPng(img);
}

}  // namespace sq
