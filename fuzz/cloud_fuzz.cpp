// Fuzzes the cloud reader on arbitrary bytes: PCD (ascii, binary, binary_compressed), PLY and
// the text format are all reached through content detection.
#include <cstddef>
#include <cstdint>
#include <string>

#include "sq/io/cloud_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  sq::CloudReadOptions options;
  options.max_points = 1'000'000;  // keeps a lying header from asking for gigabytes
  auto result = sq::ParseCloud(std::string(reinterpret_cast<const char*>(data), size), "fuzz", options);
  if (result.ok()) {
    // Whatever was accepted must be consistent and encodable.
    const auto& c = result->cloud;
    if (c.has_rgb() && c.rgb.size() != c.size()) __builtin_trap();
    if (c.extra.size() != c.size() * c.extra_names.size()) __builtin_trap();
  }
  return 0;
}
