// Image files: decoding PNG, JPEG, BMP, PNM (binary), TGA and GIF, and encoding PNG, with stb_image
// (Debian's libstb). Not OpenCV's imgcodecs: loading that library (it brings GDAL, TIFF, WebP,
// OpenEXR and more) costs about 135 ms of CPU per process, libstb well under 1 ms.
#pragma once

#include <string>

#include "sq/core/image.h"
#include "sq/core/status.h"

namespace sq {

// Decodes an encoded image (the bytes of a file). grey = true gives one channel (colour converted
// with the ITU-R BT.601 weights OpenCV's BGR2GRAY uses: Y = 0.299 R + 0.587 G + 0.114 B, rounded);
// otherwise three channels in B, G, R order (a grey file replicated, alpha dropped). 16-bit files
// are reduced to 8 bits. kInvalidInput naming `name` when the bytes are not an image it reads.
Expected<Image> DecodeImage(const std::string& bytes, bool grey, const std::string& name);

// The PNG encoding of a 1- or 3-channel (B, G, R) image. kInvalidArgument for an empty image or
// another channel count. The view form encodes rows in place (a cv::Mat's, without a copy first).
Expected<std::string> EncodePng(const Image& image);
Expected<std::string> EncodePng(const ImageView& image);

// ReadFileBytes + DecodeImage ("-" = stdin).
Expected<Image> ReadImage(const std::string& path, bool grey = false);
// EncodePng + WriteFileAtomically ("-" = stdout). kIoError on failure.
Status WriteImagePng(const Image& image, const std::string& path);

}  // namespace sq
