// Private to the stereo module: conversions between the public stereo types and OpenCV's, so that OpenCV
// stays out of the public headers.
#pragma once

#include <opencv2/core.hpp>

#include "sq/core/geometry.h"
#include "sq/stereo/stereo_image.h"

namespace sq::internal {

// A cv::Mat header over the image's bytes (no copy; valid while `image` lives unchanged).
inline cv::Mat MatView(const Image& image) {
  return cv::Mat(image.height, image.width, image.channels == 1 ? CV_8UC1 : CV_8UC3,
                 const_cast<std::uint8_t*>(image.data.data()));
}

inline Image ImageFromMat(const cv::Mat& mat) {
  return CopyImage(ImageView{mat.cols, mat.rows, mat.channels(), mat.data, mat.step[0]});
}

inline cv::Matx33d ToCv(const Matrix3d& m) {
  cv::Matx33d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m(i, j);
  return r;
}

inline Matrix3d FromCv(const cv::Mat& m) {
  Matrix3d r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m.at<double>(i, j);
  return r;
}

}  // namespace sq::internal
