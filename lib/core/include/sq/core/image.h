// A small owning 8-bit image: what the stereo module matches and the renderer draws, in a type that
// needs no image library in the public headers.
#pragma once

#include <algorithm>
#include <cstddef>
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

// Rows of 8-bit pixels owned by someone else (an Image, or another library's image such as a
// cv::Mat: data, step), `stride` bytes apart; valid while the owner lives unchanged.
struct ImageView {
  int width = 0;
  int height = 0;
  int channels = 0;
  const std::uint8_t* data = nullptr;
  std::size_t stride = 0;  // bytes from one row to the next, >= width * channels

  const std::uint8_t* row(int y) const { return data + std::size_t(y) * stride; }
};

inline ImageView View(const Image& image) {
  return {image.width, image.height, image.channels, image.data.data(), std::size_t(image.width) * image.channels};
}

// An owning copy of the viewed rows.
inline Image CopyImage(const ImageView& view) {
  Image image;
  image.width = view.width;
  image.height = view.height;
  image.channels = view.channels;
  const std::size_t row_bytes = std::size_t(view.width) * view.channels;
  image.data.resize(row_bytes * view.height);
  for (int y = 0; y < view.height; ++y) std::copy_n(view.row(y), row_bytes, image.row(y));
  return image;
}

}  // namespace sq
