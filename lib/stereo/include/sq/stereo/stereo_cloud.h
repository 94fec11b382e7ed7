// From a calibrated stereo pair to an organized metric point cloud with colour.
//
// Unrectified rigs are rectified first (OpenCV stereoRectify with zero disparity at infinity,
// alpha 0: only valid pixels, then initUndistortRectifyMap + remap). The disparity d of a left
// rectified pixel (u, v) gives the point, in the left rectified frame,
//   Z = f * B / (d + doffs),  X = (u - cx) * Z / f,  Y = (v - cy) * Z / f,
// which is rotated back into the left camera's optical frame (p_left = R1^T p_rect, R1 the
// rectifying rotation) and then mapped by the calibration's (or the caller's) output_from_left.
#pragma once

#include <array>
#include <limits>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "sq/core/cloud.h"
#include "sq/stereo/stereo_calibration.h"
#include "sq/stereo/stereo_image.h"
#include "sq/stereo/stereo_match.h"

namespace sq {

// The rectified geometry of a rig.
struct RectifiedGeometry {
  int width = 0;  // rectified image size [px]
  int height = 0;
  double focal_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;
  double baseline_m = 0.0;
  double doffs_px = 0.0;
  Matrix3d rect_from_left = Matrix3d::Identity();  // R1: left optical frame -> left rectified frame
};

// Rectifies image pairs of one rig; the maps are computed once (move-only).
class StereoRectifier {
 public:
  // Fails (kInvalidInput) when the calibration's image size differs from width x height.
  static Expected<StereoRectifier> Create(const StereoCalibration& calibration, int width, int height);
  StereoRectifier(StereoRectifier&&) noexcept;
  StereoRectifier& operator=(StereoRectifier&&) noexcept;
  ~StereoRectifier();

  const RectifiedGeometry& geometry() const { return geometry_; }
  // The rectified image (bilinear; nearest for masks). Rectified rigs: a copy.
  Image RectifyLeft(const Image& image, bool nearest = false) const;
  Image RectifyRight(const Image& image) const;

 private:
  StereoRectifier();
  struct Maps;
  RectifiedGeometry geometry_;
  std::unique_ptr<Maps> maps_;  // null for an already rectified rig
};

struct StereoCloudOptions {
  StereoMatchOptions match;
  // Depth range [m] along the left rectified optical axis; points outside are NaN. min_depth_m > 0
  // also bounds the disparity search when match.num_disparities is 0 and the calibration gives no
  // hint (d_max = f B / min_depth - doffs).
  double min_depth_m = 0.0;
  // 0 (the default): the farthest depth the disparity resolves, where one pixel of disparity
  // changes the depth by `max_depth_step` of itself: dz / z = 1 px / (d + doffs), so the cut is
  // z_max = f B max_depth_step / 1 px. Beyond it a match error of a pixel moves a point by more
  // than that share of its depth, and near-zero disparities put points kilometres away (an
  // OpenCV chessboard pair: 1,001 of 307,193 points beyond 50 m, the farthest at 25.9 km).
  double max_depth_m = 0.0;
  // With max_depth_m 0: the largest relative depth change of one disparity pixel kept, (0, 1].
  // Default 0.1 (d + doffs >= 10 px).
  double max_depth_step = 0.1;
  // Region of interest in the rectified left image [px]: x, y, width, height; width 0 = all.
  std::array<int, 4> roi = {0, 0, 0, 0};
  // Replaces the calibration's output_from_left when set (with its frame name).
  bool override_output_transform = false;
  Isometry3d output_from_left = Isometry3d::Identity();
  std::string output_frame = "left_camera_optical";
};

Status ValidateStereoCloudOptions(const StereoCloudOptions& options);

// The farthest depth kept for a rig of focal length `focal_px` and baseline `baseline_m`: the
// options' max_depth_m when set, else f B max_depth_step (StereoCloudOptions::max_depth_m).
double MaxDepthFor(const StereoCloudOptions& options, double focal_px, double baseline_m);

struct StereoCloudResult {
  // Organized (rectified width x height), NaN where there is no depth, colour from the left image.
  PointCloud cloud;
  RectifiedGeometry geometry;
  std::size_t finite_points = 0;
  int num_disparities = 0;
  double max_depth_m = 0.0;  // the depth cut applied (MaxDepthFor)
  std::size_t matched_pixels = 0;
  std::size_t filled_pixels = 0;
  double rectify_ms = 0.0;
  double match_ms = 0.0;
  double cloud_ms = 0.0;
  double total_ms = 0.0;

  nlohmann::json ToJson() const;
};

// The cloud of one pair. `mask` (optional, may be empty) is a grey image of the left camera's
// (unrectified) size: pixels with value 0 are dropped. Images of different sizes or a calibration
// for another size are kInvalidInput.
Expected<StereoCloudResult> ComputeStereoCloud(const StereoCalibration& calibration, const Image& left,
                                               const Image& right, const Image& mask,
                                               const StereoCloudOptions& options);

// The same with a rectifier made once for the rig (StereoRectifier::Create), for a stream of pairs:
// the rectification maps are then not recomputed per pair.
Expected<StereoCloudResult> ComputeStereoCloud(const StereoRectifier& rectifier, const StereoCalibration& calibration,
                                               const Image& left, const Image& right, const Image& mask,
                                               const StereoCloudOptions& options);

// The cloud from a disparity map of the rectified left image (NaN = none): the second half of
// ComputeStereoCloud, exposed for tests and evaluation. `colour` is the rectified left image (or
// empty), `mask` a rectified mask (or empty).
PointCloud CloudFromDisparity(const DisparityMap& disparity, const RectifiedGeometry& geometry, const Image& colour,
                              const Image& mask, const StereoCloudOptions& options,
                              const Isometry3d& output_from_left, const std::string& frame);

}  // namespace sq
