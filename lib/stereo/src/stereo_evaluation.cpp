#include "sq/stereo/stereo_evaluation.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "sq/io/file_io.h"

namespace sq {

Expected<DisparityMap> ReadPfm(const std::string& path) {
  Expected<std::string> bytes = ReadFileBytes(path, std::size_t(1) << 30);
  if (!bytes.ok()) return bytes.status();
  const std::string name = DisplayName(path);
  std::istringstream in(*bytes);
  std::string magic;
  long width = 0, height = 0;
  double scale = 0;
  if (!(in >> magic >> width >> height >> scale) || (magic != "Pf" && magic != "PF"))
    return InvalidInput(name + ": not a PFM file (expected 'Pf' or 'PF', width, height, scale)");
  if (width <= 0 || height <= 0 || width > 100000 || height > 100000 || scale == 0)
    return InvalidInput(name + ": bad PFM header");
  in.get();  // the single whitespace character before the data
  const std::size_t offset = std::size_t(in.tellg());
  const int channels = magic == "PF" ? 3 : 1;
  const std::size_t needed = std::size_t(width) * height * channels * 4;
  if (bytes->size() < offset + needed)
    return InvalidInput(name + ": truncated PFM data (" + std::to_string(bytes->size() - offset) + " of " +
                        std::to_string(needed) + " bytes)");
  const bool little = scale < 0;
  const std::uint16_t probe = 1;
  const bool host_little = *reinterpret_cast<const std::uint8_t*>(&probe) == 1;
  DisparityMap map;
  map.width = int(width);
  map.height = int(height);
  map.values.resize(std::size_t(width) * height);
  const char* data = bytes->data() + offset;
  for (long file_row = 0; file_row < height; ++file_row) {
    const long y = height - 1 - file_row;  // bottom-up rows
    for (long x = 0; x < width; ++x) {
      char b[4];
      std::memcpy(b, data + (std::size_t(file_row) * width + x) * channels * 4, 4);
      if (little != host_little) {
        std::swap(b[0], b[3]);
        std::swap(b[1], b[2]);
      }
      float v;
      std::memcpy(&v, b, 4);
      map.values[std::size_t(y) * width + x] = std::isfinite(v) ? v : std::numeric_limits<float>::quiet_NaN();
    }
  }
  return map;
}

Expected<MiddleburyEvaluation> EvaluateMiddleburyPair(const std::string& folder, const StereoCloudOptions& options) {
  Expected<StereoCalibration> calib = ReadStereoCalibration(folder + "/calib.txt");
  if (!calib.ok()) return calib.status();
  if (!calib->rectified) return InvalidInput(folder + "/calib.txt: a Middlebury pair must be rectified");
  Expected<Image> left = ReadImage(folder + "/im0.png");
  if (!left.ok()) return left.status();
  Expected<Image> right = ReadImage(folder + "/im1.png");
  if (!right.ok()) return right.status();
  Expected<DisparityMap> truth = ReadPfm(folder + "/disp0GT.pfm");
  if (!truth.ok()) return truth.status();
  Expected<Image> mask = ReadImage(folder + "/mask0nocc.png", /*grey=*/true);
  if (!mask.ok()) return mask.status();
  if (truth->width != left->width || truth->height != left->height || mask->width != left->width ||
      mask->height != left->height)
    return InvalidInput(folder + ": disp0GT.pfm, mask0nocc.png and im0.png differ in size");

  StereoCloudOptions o = options;
  o.override_output_transform = true;  // depth along the (rectified = left) optical axis
  o.output_from_left = Isometry3d::Identity();
  // Every matched pixel is scored: no depth cut unless one is asked for.
  if (o.max_depth_m == 0) o.max_depth_m = std::numeric_limits<double>::infinity();
  Expected<StereoCloudResult> result = ComputeStereoCloud(*calib, *left, *right, Image(), o);
  if (!result.ok()) return result.status().WithContext(folder);

  MiddleburyEvaluation e;
  const std::size_t slash = folder.find_last_not_of('/');
  const std::string trimmed = folder.substr(0, slash + 1);
  e.name = trimmed.substr(trimmed.find_last_of('/') + 1);
  e.time_ms = result->total_ms;
  const double fb = calib->focal_px * calib->baseline_m;
  std::size_t reconstructed = 0, within = 0;
  std::vector<double> relative;
  for (int v = 0; v < truth->height; ++v) {
    for (int u = 0; u < truth->width; ++u) {
      const float d_gt = truth->at(u, v);
      if (!std::isfinite(d_gt) || mask->row(v)[u] != 255) continue;
      ++e.nonoccluded_pixels;
      const Vector3d& p = result->cloud.points[std::size_t(v) * truth->width + u];
      if (!p.allFinite()) continue;
      ++reconstructed;
      const double d = fb / p.z() - calib->doffs_px;
      if (std::abs(d - d_gt) <= 2.0) ++within;
      const double z_gt = fb / (d_gt + calib->doffs_px);
      relative.push_back(std::abs(p.z() - z_gt) / z_gt);
    }
  }
  if (e.nonoccluded_pixels == 0) return InvalidInput(folder + ": no non-occluded ground-truth pixel");
  e.reconstructed_share = double(reconstructed) / e.nonoccluded_pixels;
  e.within_2px_share = double(within) / e.nonoccluded_pixels;
  if (!relative.empty()) {
    std::nth_element(relative.begin(), relative.begin() + relative.size() / 2, relative.end());
    e.median_relative_depth_error = relative[relative.size() / 2];
  } else {
    e.median_relative_depth_error = std::numeric_limits<double>::quiet_NaN();
  }
  return e;
}

nlohmann::json MiddleburyEvaluation::ToJson() const {
  return {{"pair", name},
          {"nonoccluded_pixels", nonoccluded_pixels},
          {"reconstructed_share", reconstructed_share},
          {"within_2px_share", within_2px_share},
          {"median_relative_depth_error", median_relative_depth_error},
          {"time_ms", time_ms}};
}

}  // namespace sq
