// Images for the stereo modules: a small owning 8-bit image and a float disparity map, so that the
// public headers need no OpenCV (OpenCV stays inside lib/stereo/src).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sq/core/status.h"

namespace sq {

// Row-major 8-bit image; channels 1 (grey) or 3 (B, G, R order, as OpenCV decodes files).
struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;
  std::vector<std::uint8_t> data;  // width * height * channels bytes

  bool empty() const { return data.empty(); }
  std::uint8_t* row(int y) { return data.data() + std::size_t(y) * width * channels; }
  const std::uint8_t* row(int y) const { return data.data() + std::size_t(y) * width * channels; }
};

// Row-major disparity [px] of the left rectified image: a pixel (u, v) of the left image matches
// (u - d, v) in the right image. NaN = no disparity.
struct DisparityMap {
  int width = 0;
  int height = 0;
  std::vector<float> values;

  float at(int u, int v) const { return values[std::size_t(v) * width + u]; }
};

// Decodes an image file (PNG, JPEG, PPM, ... anything OpenCV's imgcodecs reads). grey = true
// converts to one channel, otherwise the result has 3 channels. kInvalidInput naming the file
// when it is missing or not an image.
Expected<Image> ReadImage(const std::string& path, bool grey = false);
// Encodes as PNG and writes atomically ("-" = stdout). kIoError on failure.
Status WriteImagePng(const Image& image, const std::string& path);

}  // namespace sq
