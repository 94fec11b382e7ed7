// Private to the render module: a drawn OpenCV canvas to PNG bytes through sq/io/image_io.h, so that
// the module draws with OpenCV's core and imgproc but does not load its image codecs.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include "sq/core/status.h"
#include "sq/io/image_io.h"

namespace sq::internal {

// The canvas's rows, encoded in place.
inline Expected<std::string> EncodeMatPng(const cv::Mat& mat) {
  if (mat.depth() != CV_8U || (mat.channels() != 1 && mat.channels() != 3))
    return Internal("PNG encoding takes an 8-bit image of 1 or 3 channels");
  return EncodePng(ImageView{mat.cols, mat.rows, mat.channels(), mat.data, mat.step[0]});
}

}  // namespace sq::internal
