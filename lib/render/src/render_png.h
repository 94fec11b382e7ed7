// Private to the render module: a drawn OpenCV canvas to PNG bytes through sq/io/image_io.h, so that
// the module draws with OpenCV's core and imgproc but does not load its image codecs.
#pragma once

#include <cstring>
#include <string>

#include <opencv2/core.hpp>

#include "sq/core/status.h"
#include "sq/io/image_io.h"

namespace sq::internal {

inline Expected<std::string> EncodeMatPng(const cv::Mat& mat) {
  if (mat.depth() != CV_8U || (mat.channels() != 1 && mat.channels() != 3))
    return Internal("PNG encoding takes an 8-bit image of 1 or 3 channels");
  Image image;
  image.width = mat.cols;
  image.height = mat.rows;
  image.channels = mat.channels();
  image.data.resize(std::size_t(mat.cols) * mat.rows * mat.channels());
  const std::size_t row_bytes = std::size_t(mat.cols) * mat.channels();
  for (int y = 0; y < mat.rows; ++y) std::memcpy(image.row(y), mat.ptr<std::uint8_t>(y), row_bytes);
  return EncodePng(image);
}

}  // namespace sq::internal
