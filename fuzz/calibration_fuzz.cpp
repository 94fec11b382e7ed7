// Fuzzes the stereo calibration readers (OpenCV YAML/XML through cv::FileStorage, and
// Middlebury calib.txt), recognised by content.
#include <cstddef>
#include <cstdint>
#include <string>

#include "sq/stereo/stereo_calibration.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto calibration = sq::ParseStereoCalibration(text, "fuzz.yml");
  (void)calibration;
  auto transform = sq::ParseRigidTransform(text, "fuzz.txt");
  (void)transform;
  return 0;
}
