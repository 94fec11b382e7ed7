#include "sq/io/image_io.h"

#include <cstring>
#include <limits>
#include <memory>

#include <stb/stb_image.h>
#include <stb/stb_image_write.h>

#include "sq/io/file_io.h"

namespace sq {
namespace {

// OpenCV's fixed-point BGR2GRAY weights for 8-bit images (0.299, 0.587, 0.114 in 14 bits), so that
// a colour file read as grey gives the values cv::cvtColor would.
std::uint8_t Grey(int r, int g, int b) { return std::uint8_t((r * 4899 + g * 9617 + b * 1868 + (1 << 13)) >> 14); }

struct StbFree {
  void operator()(unsigned char* p) const { stbi_image_free(p); }
};

}  // namespace

Expected<Image> DecodeImage(const std::string& bytes, bool grey, const std::string& name) {
  if (bytes.size() > std::size_t(std::numeric_limits<int>::max()))
    return InvalidInput(name + ": image file larger than 2 GiB");
  int w = 0, h = 0, n = 0;
  std::unique_ptr<unsigned char, StbFree> pixels(stbi_load_from_memory(
      reinterpret_cast<const stbi_uc*>(bytes.data()), int(bytes.size()), &w, &h, &n, /*desired_channels=*/0));
  if (!pixels)
    return InvalidInput(name + ": not an image this tool decodes (PNG, JPEG, BMP, binary PNM, TGA, GIF): " +
                        stbi_failure_reason());
  Image out;
  out.width = w;
  out.height = h;
  out.channels = grey ? 1 : 3;
  const std::size_t count = std::size_t(w) * h;
  out.data.resize(count * out.channels);
  const unsigned char* in = pixels.get();
  for (std::size_t i = 0; i < count; ++i, in += n) {
    // stb gives grey, grey + alpha, RGB or RGBA; alpha is dropped, as OpenCV's IMREAD_COLOR does.
    const int r = in[0], g = n >= 3 ? in[1] : in[0], b = n >= 3 ? in[2] : in[0];
    if (grey) {
      out.data[i] = n >= 3 ? Grey(r, g, b) : in[0];
    } else {
      out.data[3 * i] = std::uint8_t(b);
      out.data[3 * i + 1] = std::uint8_t(g);
      out.data[3 * i + 2] = std::uint8_t(r);
    }
  }
  return out;
}

Expected<std::string> EncodePng(const Image& image) {
  if (image.empty()) return InvalidArgument("cannot encode an empty image as PNG");
  if (image.width > 0 && image.height > 0 && (image.channels == 1 || image.channels == 3) &&
      image.data.size() != std::size_t(image.width) * image.height * image.channels)
    return InvalidArgument("image data does not match its width, height and channels");
  return EncodePng(View(image));
}

Expected<std::string> EncodePng(const ImageView& image) {
  if (image.data == nullptr || image.width <= 0 || image.height <= 0)
    return InvalidArgument("cannot encode an empty image as PNG");
  if (image.channels != 1 && image.channels != 3)
    return InvalidArgument("PNG encoding takes 1 or 3 channels, not " + std::to_string(image.channels));
  if (image.stride < std::size_t(image.width) * image.channels)
    return InvalidArgument("image rows are shorter than their width and channels");
  // stb writes R, G, B: colour rows are swapped into one packed buffer, grey rows are read in place.
  std::vector<std::uint8_t> rgb;
  const std::uint8_t* pixels = image.data;
  std::size_t stride = image.stride;
  if (image.channels == 3) {
    const std::size_t row_bytes = std::size_t(image.width) * 3;
    rgb.resize(row_bytes * image.height);
    for (int y = 0; y < image.height; ++y) {
      const std::uint8_t* in = image.row(y);
      std::uint8_t* out = rgb.data() + row_bytes * y;
      for (std::size_t i = 0; i < row_bytes; i += 3) {
        out[i] = in[i + 2];
        out[i + 1] = in[i + 1];
        out[i + 2] = in[i];
      }
    }
    pixels = rgb.data();
    stride = row_bytes;
  }
  std::string png;
  auto append = [](void* context, void* data, int size) {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data), std::size_t(size));
  };
  if (!stbi_write_png_to_func(append, &png, image.width, image.height, image.channels, pixels, static_cast<int>(stride)))
    return Internal("PNG encoding failed");
  return png;
}

Expected<Image> ReadImage(const std::string& path, bool grey) {
  Expected<std::string> bytes = ReadFileBytes(path, std::size_t(1) << 30);
  if (!bytes.ok()) return bytes.status();
  return DecodeImage(*bytes, grey, DisplayName(path));
}

Status WriteImagePng(const Image& image, const std::string& path) {
  Expected<std::string> png = EncodePng(image);
  if (!png.ok()) return IoError(path + ": " + png.status().message());
  return WriteFileAtomically(path, *png);
}

}  // namespace sq
