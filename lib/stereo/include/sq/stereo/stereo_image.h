// Images for the stereo modules: the 8-bit Image (sq/core/image.h, read and written by
// sq/io/image_io.h) and a float disparity map, so that the public headers need no OpenCV (OpenCV
// stays inside lib/stereo/src).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sq/core/image.h"
#include "sq/core/status.h"
#include "sq/io/image_io.h"  // ReadImage, WriteImagePng

namespace sq {

// Row-major disparity [px] of the left rectified image: a pixel (u, v) of the left image matches
// (u - d, v) in the right image. NaN = no disparity.
struct DisparityMap {
  int width = 0;
  int height = 0;
  std::vector<float> values;

  float at(int u, int v) const { return values[std::size_t(v) * width + u]; }
};

}  // namespace sq
