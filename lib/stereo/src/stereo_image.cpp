#include "sq/stereo/stereo_image.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sq/io/file_io.h"
#include "stereo_cv.h"

namespace sq {

Expected<Image> ReadImage(const std::string& path, bool grey) {
  Expected<std::string> bytes = ReadFileBytes(path, std::size_t(1) << 30);
  if (!bytes.ok()) return bytes.status();
  cv::Mat decoded;
  try {
    const cv::Mat raw(1, int(bytes->size()), CV_8U, const_cast<char*>(bytes->data()));
    decoded = cv::imdecode(raw, grey ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    return InvalidInput(DisplayName(path) + ": cannot decode the image: " + e.what());
  }
  if (decoded.empty()) return InvalidInput(DisplayName(path) + ": not an image OpenCV can decode");
  return internal::ImageFromMat(decoded);
}

Status WriteImagePng(const Image& image, const std::string& path) {
  std::vector<std::uint8_t> png;
  try {
    if (!cv::imencode(".png", internal::MatView(image), png)) return IoError(path + ": PNG encoding failed");
  } catch (const cv::Exception& e) {
    return IoError(path + ": PNG encoding failed: " + e.what());
  }
  return WriteFileAtomically(path, std::string(png.begin(), png.end()));
}

}  // namespace sq
