// Accuracy of stereo-cloud against Middlebury 2014 ground truth (a pair folder holding im0.png,
// im1.png, calib.txt, disp0GT.pfm, mask0nocc.png).
//
// Over the non-occluded ground-truth pixels (mask0nocc == 255 and a finite disp0GT value), from
// the cloud ComputeStereoCloud writes (whole pipeline: calibration reading, matching, depth):
//   reconstructed: the share with a finite point;
//   within_2px:    the share whose disparity, recovered from the point's depth as
//                  d = f B / Z - doffs, is within 2 px of the truth (holes count as misses);
//   median relative depth error: median over reconstructed pixels of |Z - Z_gt| / Z_gt with
//                  Z_gt = f B / (d_gt + doffs).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "sq/stereo/stereo_cloud.h"
#include "sq/stereo/stereo_image.h"

namespace sq {

// A PFM file ("Pf" grey or "PF" colour, first channel kept): rows stored bottom-up, a negative
// scale meaning little-endian. Non-finite values (Middlebury: inf = unknown) become NaN.
Expected<DisparityMap> ReadPfm(const std::string& path);

struct MiddleburyEvaluation {
  std::string name;                     // the pair folder's name
  std::size_t nonoccluded_pixels = 0;
  double reconstructed_share = 0.0;     // 0..1
  double within_2px_share = 0.0;        // 0..1
  double median_relative_depth_error = 0.0;  // 0..1 (0.004 = 0.4 %)
  double time_ms = 0.0;                 // ComputeStereoCloud
  nlohmann::json ToJson() const;
};

Expected<MiddleburyEvaluation> EvaluateMiddleburyPair(const std::string& folder, const StereoCloudOptions& options);

}  // namespace sq
