#include "sq/stereo/stereo_cloud.h"

#include <chrono>
#include <cmath>
#include <limits>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "stereo_cv.h"

namespace sq {
namespace {

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

std::string SizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

}  // namespace

struct StereoRectifier::Maps {
  cv::Mat left_x, left_y, right_x, right_y;  // CV_16SC2 + CV_16UC1 fixed-point maps
};

StereoRectifier::StereoRectifier() = default;
StereoRectifier::StereoRectifier(StereoRectifier&&) noexcept = default;
StereoRectifier& StereoRectifier::operator=(StereoRectifier&&) noexcept = default;
StereoRectifier::~StereoRectifier() = default;

Expected<StereoRectifier> StereoRectifier::Create(const StereoCalibration& c, int width, int height) {
  if ((c.width > 0 && c.width != width) || (c.height > 0 && c.height != height))
    return InvalidInput("the calibration is for " + SizeText(c.width, c.height) + " images, the images are " +
                        SizeText(width, height));
  StereoRectifier r;
  RectifiedGeometry& g = r.geometry_;
  g.width = width;
  g.height = height;
  if (c.rectified) {
    g.focal_px = c.focal_px;
    g.cx_px = c.cx_px;
    g.cy_px = c.cy_px;
    g.baseline_m = c.baseline_m;
    g.doffs_px = c.doffs_px;
    return r;
  }
  try {
    const cv::Size size(width, height);
    cv::Mat k1(internal::ToCv(c.K1)), k2(internal::ToCv(c.K2)), rot(internal::ToCv(c.R));
    cv::Mat t = (cv::Mat_<double>(3, 1) << c.T.x(), c.T.y(), c.T.z());
    cv::Mat r1, r2, p1, p2, q;
    cv::stereoRectify(k1, cv::Mat(c.D1), k2, cv::Mat(c.D2), size, rot, t, r1, r2, p1, p2, q,
                      cv::CALIB_ZERO_DISPARITY, 0.0, size);
    if (std::abs(p2.at<double>(1, 3)) > 1e-9 * std::abs(p2.at<double>(0, 3)) + 1e-12 || !(p2.at<double>(0, 3) < 0))
      return InvalidInput("the calibration is not a horizontal rig with the right camera on the +x side of the left");
    g.focal_px = p1.at<double>(0, 0);
    g.cx_px = p1.at<double>(0, 2);
    g.cy_px = p1.at<double>(1, 2);
    g.baseline_m = -p2.at<double>(0, 3) / p2.at<double>(0, 0);
    g.doffs_px = p2.at<double>(0, 2) - p1.at<double>(0, 2);
    g.rect_from_left = internal::FromCv(r1);
    r.maps_ = std::make_unique<Maps>();
    cv::initUndistortRectifyMap(k1, cv::Mat(c.D1), r1, p1, size, CV_16SC2, r.maps_->left_x, r.maps_->left_y);
    cv::initUndistortRectifyMap(k2, cv::Mat(c.D2), r2, p2, size, CV_16SC2, r.maps_->right_x, r.maps_->right_y);
  } catch (const cv::Exception& e) {
    return InvalidInput(std::string("rectification failed: ") + e.what());
  }
  return r;
}

Image StereoRectifier::RectifyLeft(const Image& image, bool nearest) const {
  if (!maps_) return image;
  cv::Mat out;
  cv::remap(internal::MatView(image), out, maps_->left_x, maps_->left_y, nearest ? cv::INTER_NEAREST : cv::INTER_LINEAR);
  return internal::ImageFromMat(out);
}

Image StereoRectifier::RectifyRight(const Image& image) const {
  if (!maps_) return image;
  cv::Mat out;
  cv::remap(internal::MatView(image), out, maps_->right_x, maps_->right_y, cv::INTER_LINEAR);
  return internal::ImageFromMat(out);
}

Status ValidateStereoCloudOptions(const StereoCloudOptions& o) {
  SQ_RETURN_IF_ERROR(ValidateStereoMatchOptions(o.match));
  if (!(o.min_depth_m >= 0) || !(o.max_depth_m >= 0) || (o.max_depth_m > 0 && !(o.max_depth_m > o.min_depth_m)))
    return InvalidArgument("the depth range must satisfy 0 <= min_depth < max_depth (max_depth 0: from the calibration)");
  if (!(o.max_depth_step > 0 && o.max_depth_step <= 1))
    return InvalidArgument("max_depth_step must be in (0, 1]");
  if (o.roi[0] < 0 || o.roi[1] < 0 || o.roi[2] < 0 || o.roi[3] < 0)
    return InvalidArgument("the region of interest must have non-negative x, y, width, height");
  return Status::Ok();
}

double MaxDepthFor(const StereoCloudOptions& o, double focal_px, double baseline_m) {
  return o.max_depth_m > 0 ? o.max_depth_m : focal_px * std::abs(baseline_m) * o.max_depth_step;
}

PointCloud CloudFromDisparity(const DisparityMap& disparity, const RectifiedGeometry& g, const Image& colour,
                              const Image& mask, const StereoCloudOptions& options,
                              const Isometry3d& output_from_left, const std::string& frame) {
  PointCloud cloud;
  const int w = disparity.width, h = disparity.height;
  cloud.width = std::uint32_t(w);
  cloud.height = std::uint32_t(h);
  cloud.frame = frame;
  // The left camera's centre, where every point was seen from: the PCD's VIEWPOINT.
  cloud.sensor_origin = output_from_left.translation();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  cloud.points.assign(std::size_t(w) * h, Vector3d(nan, nan, nan));
  const bool has_colour = colour.width == w && colour.height == h && !colour.empty();
  if (has_colour) cloud.rgb.assign(cloud.points.size(), 0u);
  const bool has_mask = mask.width == w && mask.height == h && mask.channels == 1;
  int x0 = 0, y0 = 0, x1 = w, y1 = h;
  if (options.roi[2] > 0 && options.roi[3] > 0) {
    x0 = std::min(w, options.roi[0]);
    y0 = std::min(h, options.roi[1]);
    x1 = std::min(w, options.roi[0] + options.roi[2]);
    y1 = std::min(h, options.roi[1] + options.roi[3]);
  }
  // p_out = output_from_left * R1^T * p_rect: one affine map for every point.
  Isometry3d out_from_rect = output_from_left;
  out_from_rect.linear() = output_from_left.linear() * g.rect_from_left.transpose();
  const double fb = g.focal_px * g.baseline_m;
  const double max_depth_m = MaxDepthFor(options, g.focal_px, g.baseline_m);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = std::size_t(v) * w + u;
      if (has_colour) {
        const std::uint8_t* p = colour.row(v) + std::size_t(u) * colour.channels;
        cloud.rgb[i] = colour.channels == 3 ? (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[1]) << 8) | p[0]
                                            : std::uint32_t(p[0]) * 0x010101u;
      }
      if (u < x0 || u >= x1 || v < y0 || v >= y1) continue;
      if (has_mask && mask.row(v)[u] == 0) continue;
      const double d = disparity.values[i];
      if (!std::isfinite(d) || d + g.doffs_px <= 0) continue;
      const double z = fb / (d + g.doffs_px);
      if (z < options.min_depth_m || z > max_depth_m) continue;
      const Vector3d p_rect((u - g.cx_px) * z / g.focal_px, (v - g.cy_px) * z / g.focal_px, z);
      cloud.points[i] = out_from_rect * p_rect;
    }
  }
  return cloud;
}

Expected<StereoCloudResult> ComputeStereoCloud(const StereoCalibration& calibration, const Image& left,
                                               const Image& right, const Image& mask,
                                               const StereoCloudOptions& options) {
  SQ_RETURN_IF_ERROR(ValidateStereoCloudOptions(options));
  const auto t0 = std::chrono::steady_clock::now();
  if (left.empty() || right.empty()) return InvalidInput("empty image");
  if (left.width != right.width || left.height != right.height)
    return InvalidInput("the left image is " + SizeText(left.width, left.height) + " but the right image is " +
                        SizeText(right.width, right.height));
  if (!mask.empty() && (mask.width != left.width || mask.height != left.height || mask.channels != 1))
    return InvalidInput("the mask must be a grey image of the left image's size " + SizeText(left.width, left.height));
  Expected<StereoRectifier> rectifier = StereoRectifier::Create(calibration, left.width, left.height);
  if (!rectifier.ok()) return rectifier.status();
  const double create_ms = MsSince(t0);
  Expected<StereoCloudResult> result = ComputeStereoCloud(*rectifier, calibration, left, right, mask, options);
  if (result.ok()) {
    result->rectify_ms += create_ms;
    result->total_ms += create_ms;
  }
  return result;
}

Expected<StereoCloudResult> ComputeStereoCloud(const StereoRectifier& rectifier, const StereoCalibration& calibration,
                                               const Image& left, const Image& right, const Image& mask,
                                               const StereoCloudOptions& options) {
  SQ_RETURN_IF_ERROR(ValidateStereoCloudOptions(options));
  const auto t0 = std::chrono::steady_clock::now();
  if (left.width != rectifier.geometry().width || left.height != rectifier.geometry().height ||
      right.width != left.width || right.height != left.height)
    return InvalidInput("the images (" + SizeText(left.width, left.height) + ", " + SizeText(right.width, right.height) +
                        ") do not have the rectifier's size " +
                        SizeText(rectifier.geometry().width, rectifier.geometry().height));
  if (!mask.empty() && (mask.width != left.width || mask.height != left.height || mask.channels != 1))
    return InvalidInput("the mask must be a grey image of the left image's size " + SizeText(left.width, left.height));
  StereoCloudResult result;
  result.geometry = rectifier.geometry();
  const Image left_rect = rectifier.RectifyLeft(left);
  const Image right_rect = rectifier.RectifyRight(right);
  const Image mask_rect = mask.empty() ? Image() : rectifier.RectifyLeft(mask, /*nearest=*/true);
  result.rectify_ms = MsSince(t0);

  const RectifiedGeometry& g = result.geometry;
  int fallback = 128;
  if (calibration.num_disparities_hint > 0)
    fallback = calibration.num_disparities_hint;
  else if (options.min_depth_m > 0)
    fallback = int(std::ceil(g.focal_px * g.baseline_m / options.min_depth_m - g.doffs_px)) - options.match.min_disparity;
  fallback = std::clamp(fallback, 16, 1024);
  const auto t1 = std::chrono::steady_clock::now();
  Expected<StereoMatchResult> match = MatchStereo(left_rect, right_rect, options.match, fallback);
  if (!match.ok()) return match.status();
  result.match_ms = MsSince(t1);
  result.num_disparities = match->num_disparities;
  result.max_depth_m = MaxDepthFor(options, g.focal_px, g.baseline_m);
  result.matched_pixels = match->matched_pixels;
  result.filled_pixels = match->filled_pixels;

  const auto t2 = std::chrono::steady_clock::now();
  const Isometry3d& output_from_left =
      options.override_output_transform ? options.output_from_left : calibration.output_from_left;
  const std::string& frame = options.override_output_transform ? options.output_frame : calibration.output_frame;
  result.cloud = CloudFromDisparity(match->disparity, g, left_rect, mask_rect, options, output_from_left, frame);
  for (const Vector3d& p : result.cloud.points) result.finite_points += p.allFinite() ? 1 : 0;
  result.cloud_ms = MsSince(t2);
  result.total_ms = MsSince(t0);
  return result;
}

nlohmann::json StereoCloudResult::ToJson() const {
  return {{"width", cloud.width},
          {"height", cloud.height},
          {"frame", cloud.frame},
          {"finite_points", finite_points},
          {"num_disparities", num_disparities},
          {"max_depth_m", max_depth_m},
          {"matched_pixels", matched_pixels},
          {"filled_pixels", filled_pixels},
          {"focal_px", geometry.focal_px},
          {"baseline_m", geometry.baseline_m},
          {"doffs_px", geometry.doffs_px},
          {"rectify_ms", rectify_ms},
          {"match_ms", match_ms},
          {"cloud_ms", cloud_ms},
          {"total_ms", total_ms}};
}

}  // namespace sq
