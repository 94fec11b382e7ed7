#include "sq/stereo/stereo_match.h"

#include <chrono>
#include <cmath>
#include <limits>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "stereo_cv.h"

namespace sq {
namespace {

int RoundUp16(int n) { return ((n + 15) / 16) * 16; }

// Step 2 of the header: background filling of rejected runs, row by row (negative = hole).
std::size_t FillHoles(cv::Mat& disparity) {
  std::size_t filled = 0;
  for (int y = 0; y < disparity.rows; ++y) {
    float* d = disparity.ptr<float>(y);
    int x = 0;
    while (x < disparity.cols) {
      if (d[x] >= 0) {
        ++x;
        continue;
      }
      const int start = x;
      while (x < disparity.cols && d[x] < 0) ++x;
      const float before = start > 0 ? d[start - 1] : -1.0f;
      const float after = x < disparity.cols ? d[x] : -1.0f;
      const float value = before < 0 ? after : after < 0 ? before : std::min(before, after);
      if (value < 0) continue;  // a row without any match
      for (int k = start; k < x; ++k) d[k] = value;
      filled += std::size_t(x - start);
    }
  }
  return filled;
}

// Step 3 of the header, as two 1-D passes (rows, then columns) of the disparity-range-weighted
// mean: 2 (2r+1) taps per pixel instead of (2r+1)^2 (OpenCV's bilateralFilter, which is not
// separable, cost three times more here for the same Middlebury scores). Weights
// exp(-(d_i - d)^2 / (2 sigma^2)) come from a table in steps of sigma / 16 up to 4 sigma; holes
// (negative) neither contribute nor change.
void SmoothSeparable(cv::Mat& disparity, int radius, double sigma) {
  constexpr int kSteps = 16;
  std::vector<float> table(4 * kSteps + 1);
  for (std::size_t i = 0; i < table.size(); ++i) table[i] = float(std::exp(-0.5 * std::pow(double(i) / kSteps, 2)));
  const float scale = float(kSteps / sigma);
  const float limit = float(4 * kSteps);
  auto pass = [&](const cv::Mat& in, cv::Mat& out) {  // along rows
    out.create(in.size(), CV_32F);
    cv::parallel_for_(cv::Range(0, in.rows), [&](const cv::Range& rows) {
      for (int y = rows.start; y < rows.end; ++y) {
        const float* src = in.ptr<float>(y);
        float* dst = out.ptr<float>(y);
        for (int x = 0; x < in.cols; ++x) {
          const float d = src[x];
          if (d < 0) {
            dst[x] = d;
            continue;
          }
          float sum = 0, weight = 0;
          for (int k = std::max(0, x - radius); k <= std::min(in.cols - 1, x + radius); ++k) {
            if (src[k] < 0) continue;
            const float t = std::abs(src[k] - d) * scale;
            if (t >= limit) continue;
            const float w = table[int(t + 0.5f)];
            sum += w * src[k];
            weight += w;
          }
          dst[x] = sum / weight;
        }
      }
    });
  };
  cv::Mat tmp, transposed, smoothed;
  pass(disparity, tmp);
  cv::transpose(tmp, transposed);
  pass(transposed, smoothed);
  cv::transpose(smoothed, disparity);
}

}  // namespace

Status ValidateStereoMatchOptions(const StereoMatchOptions& o) {
  if (o.num_disparities < 0 || o.num_disparities > 1024) return InvalidArgument("num_disparities must be in 0..1024");
  if (o.block_size < 1 || o.block_size > 11 || o.block_size % 2 == 0)
    return InvalidArgument("block_size must be odd, 1..11");
  if (o.p1 < 0 || o.p2 < 0) return InvalidArgument("p1 and p2 must be >= 0");
  if (o.p1 > 0 && o.p2 > 0 && o.p2 <= o.p1) return InvalidArgument("p2 must be larger than p1");
  if (o.uniqueness_ratio < 0 || o.uniqueness_ratio > 100) return InvalidArgument("uniqueness_ratio must be in 0..100");
  if (o.pre_filter_cap < 1 || o.pre_filter_cap > 63) return InvalidArgument("pre_filter_cap must be in 1..63");
  if (o.speckle_window < 0 || o.speckle_range < 0) return InvalidArgument("speckle_window and speckle_range must be >= 0");
  if (o.smooth_radius_px < 0 || o.smooth_radius_px > 15) return InvalidArgument("smooth_radius_px must be in 0..15");
  if (!(o.smooth_sigma_px > 0)) return InvalidArgument("smooth_sigma_px must be > 0");
  return Status::Ok();
}

Expected<StereoMatchResult> MatchStereo(const Image& left, const Image& right, const StereoMatchOptions& options,
                                        int num_disparities_fallback) {
  SQ_RETURN_IF_ERROR(ValidateStereoMatchOptions(options));
  if (left.empty() || right.empty()) return InvalidInput("empty image");
  if (left.width != right.width || left.height != right.height)
    return InvalidInput("the images differ in size: " + std::to_string(left.width) + "x" + std::to_string(left.height) +
                        " and " + std::to_string(right.width) + "x" + std::to_string(right.height));
  if (left.channels != right.channels) return InvalidInput("the images differ in channels");
  const auto t0 = std::chrono::steady_clock::now();
  StereoMatchResult result;
  const int n = RoundUp16(options.num_disparities > 0 ? options.num_disparities : std::max(16, num_disparities_fallback));
  result.num_disparities = n;
  const int cn = left.channels;
  const int b = options.block_size;
  const int p1 = options.p1 > 0 ? options.p1 : 4 * cn * b * b;
  const int p2 = options.p2 > 0 ? options.p2 : std::max(p1 + 1, 32 * cn * b * b);

  cv::Mat disparity;  // float px, negative = none
  try {
    const cv::Ptr<cv::StereoSGBM> sgbm =
        cv::StereoSGBM::create(options.min_disparity, n, b, p1, p2, options.disp12_max_diff, options.pre_filter_cap,
                               options.uniqueness_ratio, options.speckle_window, options.speckle_range,
                               cv::StereoSGBM::MODE_SGBM_3WAY);
    const int pad = options.pad_left ? n + std::max(0, options.min_disparity) : 0;
    cv::Mat l = internal::MatView(left), r = internal::MatView(right);
    if (pad > 0) {
      cv::copyMakeBorder(l, l, 0, 0, pad, 0, cv::BORDER_REPLICATE);
      cv::copyMakeBorder(r, r, 0, 0, pad, 0, cv::BORDER_REPLICATE);
    }
    cv::Mat fixed;  // 16 * disparity, CV_16S
    sgbm->compute(l, r, fixed);
    fixed = fixed.colRange(pad, fixed.cols);
    // Invalid pixels hold (min_disparity - 1) * 16.
    const cv::Mat invalid = fixed < options.min_disparity * 16;
    fixed.convertTo(disparity, CV_32F, 1.0 / 16.0);
    disparity.setTo(-1.0f, invalid);
    if (options.min_disparity < 0) {
      // Negative disparities are legitimate here: shift so that "negative = hole" still holds.
      disparity -= float(options.min_disparity);
      disparity.setTo(-1.0f, invalid);
    }
    result.matched_pixels = std::size_t(disparity.total()) - std::size_t(cv::countNonZero(invalid));
    if (options.fill_holes) result.filled_pixels = FillHoles(disparity);
    if (options.smooth_radius_px > 0) SmoothSeparable(disparity, options.smooth_radius_px, options.smooth_sigma_px);
    if (options.min_disparity < 0) {
      const cv::Mat valid = disparity >= 0;
      cv::Mat shifted = disparity + float(options.min_disparity);
      shifted.copyTo(disparity, valid);
      disparity.setTo(std::numeric_limits<float>::quiet_NaN(), ~valid);
    } else {
      disparity.setTo(std::numeric_limits<float>::quiet_NaN(), disparity < 0);
    }
  } catch (const cv::Exception& e) {
    return Internal(std::string("stereo matching failed: ") + e.what());
  }
  result.disparity.width = disparity.cols;
  result.disparity.height = disparity.rows;
  result.disparity.values.assign(disparity.begin<float>(), disparity.end<float>());
  result.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace sq
