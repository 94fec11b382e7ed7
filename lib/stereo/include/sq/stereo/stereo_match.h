// Dense matching of a rectified pair: OpenCV's semi-global block matching (StereoSGBM, 3-way
// mode), plus three steps that make its output complete and accurate enough for metric clouds:
//  1. left padding: SGBM leaves the leftmost num_disparities columns empty because their search
//     range leaves the right image; matching on images padded by num_disparities replicated
//     columns gives those pixels a disparity (their true match is inside the right image whenever
//     they are not occluded);
//  2. hole filling: each run of pixels SGBM rejected (uniqueness, speckles) takes, row by row, the
//     smaller of the two disparities bounding it: holes are mostly occlusions or textureless
//     patches, and the farther (background) side is the better guess there;
//  3. smoothing: each disparity becomes the mean of its 2r+1 neighbours along the row, then
//     along the column, weighted by exp(-(d_i - d)^2 / (2 sigma^2)) (a separable bilateral filter
//     on the disparity alone), which averages the sub-pixel noise on surfaces without blurring
//     depth edges (neighbours a few px of disparity away get no weight).
// Defaults were tuned on the four Middlebury 2014 quarter-size training pairs Adirondack, Recycle,
// Playtable and ArtL (docs/stereo-cloud.md; no held-out pair).
#pragma once

#include <string>

#include "sq/core/status.h"
#include "sq/stereo/stereo_image.h"

namespace sq {

struct StereoMatchOptions {
  // Disparity search range [px], a multiple of 16 (rounded up); 0 = from the calibration's hint,
  // else from the depth range (min_depth), else 128.
  int num_disparities = 0;
  // Smallest disparity searched [px]; may be negative for rigs that converge.
  int min_disparity = 0;
  // Matching block side [px], odd, 1..11.
  int block_size = 5;
  // SGBM smoothness penalties for disparity changes of 1 px (p1) and more (p2); 0 = the defaults
  // 4 * channels * block_size^2 and 32 * channels * block_size^2 (300 and 2400 for colour, block 5).
  int p1 = 0;
  int p2 = 0;
  // Margin [%] by which the best cost must beat the second best, 0..100.
  int uniqueness_ratio = 10;
  // Speckle filter: connected regions smaller than speckle_window px whose disparity varies by at
  // most speckle_range px are removed (0 disables).
  int speckle_window = 100;
  int speckle_range = 2;
  // Clipping of SGBM's horizontal-derivative prefilter, 1..63 (OpenCV uses at least 15). The
  // maximum keeps the most texture: +3 points within 2 px on ArtL over 15.
  int pre_filter_cap = 63;
  // Maximum left-right disparity difference [px] (SGBM's internal check); <= 0 disables.
  int disp12_max_diff = 0;
  // Step 1, 2 and 3 above.
  bool pad_left = true;
  bool fill_holes = true;
  int smooth_radius_px = 4;       // 0 disables smoothing
  double smooth_sigma_px = 1.0;   // disparity difference scale of the smoothing [px], > 0
};

// Ok, or kInvalidArgument naming the bad field.
Status ValidateStereoMatchOptions(const StereoMatchOptions& options);

struct StereoMatchResult {
  DisparityMap disparity;        // size of the left image; NaN where no disparity
  int num_disparities = 0;       // the search range used
  std::size_t matched_pixels = 0;  // pixels SGBM gave a disparity
  std::size_t filled_pixels = 0;   // pixels given one by hole filling
  double time_ms = 0.0;
};

// Disparity of the left image of a rectified pair of equal size (grey or colour, same channels).
// `num_disparities_fallback` is used when options.num_disparities is 0.
Expected<StereoMatchResult> MatchStereo(const Image& left, const Image& right, const StereoMatchOptions& options,
                                        int num_disparities_fallback = 128);

}  // namespace sq
