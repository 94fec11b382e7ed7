// A small owning 8-bit image: what the stereo module matches and the renderer draws, in a type that
// needs no image library in the public headers.
#pragma once

#include <cstdint>
#include <vector>

namespace sq {

// Row-major 8-bit image; channels 1 (grey) or 3 (B, G, R order, as OpenCV stores colour).
struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;
  std::vector<std::uint8_t> data;  // width * height * channels bytes

  bool empty() const { return data.empty(); }
  std::uint8_t* row(int y) { return data.data() + std::size_t(y) * width * channels; }
  const std::uint8_t* row(int y) const { return data.data() + std::size_t(y) * width * channels; }
};

}  // namespace sq
