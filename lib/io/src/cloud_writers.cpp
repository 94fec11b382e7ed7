#include "cloud_writers.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <lzf.h>

namespace sq::internal {
namespace {

// One float per field and point: x, y, z, [rgb as the float whose bits are 0x00RRGGBB], extras.
struct FlatCloud {
  std::vector<std::string> names;
  std::size_t fields = 0;
  std::vector<float> values;  // point-major
};

FlatCloud Flatten(const PointCloud& c) {
  FlatCloud f;
  f.names = {"x", "y", "z"};
  if (c.has_rgb()) f.names.push_back("rgb");
  for (const auto& e : c.extra_names) f.names.push_back(e);
  f.fields = f.names.size();
  f.values.resize(c.size() * f.fields);
  const std::size_t k = c.extra_names.size();
  for (std::size_t i = 0; i < c.size(); ++i) {
    float* row = &f.values[i * f.fields];
    row[0] = static_cast<float>(c.points[i].x());
    row[1] = static_cast<float>(c.points[i].y());
    row[2] = static_cast<float>(c.points[i].z());
    std::size_t j = 3;
    if (c.has_rgb()) std::memcpy(&row[j++], &c.rgb[i], 4);
    for (std::size_t e = 0; e < k; ++e) row[j++] = c.extra[i * k + e];
  }
  return f;
}

void AppendFloatText(std::string* out, float v) {
  char buf[32];
  const int n = std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(v));  // round-trips a float
  out->append(buf, n);
}

}  // namespace

Expected<std::string> EncodePcd(const PointCloud& c, CloudFormat format) {
  const FlatCloud f = Flatten(c);
  const bool organized = c.organized() && std::size_t(c.width) * c.height == c.size();
  const std::size_t width = organized ? c.width : c.size(), height = organized ? c.height : 1;
  // The sensor origin (PointCloud::sensor_origin, 0 0 0 without one), as decimals that read back exactly.
  std::string origin = "0 0 0";
  if (c.sensor_origin.has_value()) {
    origin.clear();
    for (int k = 0; k < 3; ++k) {
      const double v = (*c.sensor_origin)[k];
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.15g", v);
      if (std::strtod(buf, nullptr) != v) std::snprintf(buf, sizeof buf, "%.17g", v);
      origin += (k ? " " : "") + std::string(buf);
    }
  }
  std::string out = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS";
  for (const auto& n : f.names) out += " " + n;
  out += "\nSIZE";
  for (std::size_t i = 0; i < f.fields; ++i) out += " 4";
  out += "\nTYPE";
  for (std::size_t i = 0; i < f.fields; ++i) out += " F";
  out += "\nCOUNT";
  for (std::size_t i = 0; i < f.fields; ++i) out += " 1";
  out += "\nWIDTH " + std::to_string(width) + "\nHEIGHT " + std::to_string(height) +
         "\nVIEWPOINT " + origin + " 1 0 0 0\nPOINTS " + std::to_string(c.size()) + "\nDATA ";
  const std::size_t bytes = f.values.size() * sizeof(float);
  switch (format) {
    case CloudFormat::kPcdAscii: {
      out += "ascii\n";
      out.reserve(out.size() + f.values.size() * 12);
      for (std::size_t i = 0; i < c.size(); ++i) {
        for (std::size_t j = 0; j < f.fields; ++j) {
          if (j) out.push_back(' ');
          AppendFloatText(&out, f.values[i * f.fields + j]);
        }
        out.push_back('\n');
      }
      return out;
    }
    case CloudFormat::kPcdBinary:
      out += "binary\n";
      out.append(reinterpret_cast<const char*>(f.values.data()), bytes);
      return out;
    case CloudFormat::kPcdBinaryCompressed: {
      out += "binary_compressed\n";
      // Field by field (all x, then all y, ...), as PCL lays it out before compressing.
      std::vector<float> soa(f.values.size());
      for (std::size_t j = 0; j < f.fields; ++j)
        for (std::size_t i = 0; i < c.size(); ++i) soa[j * c.size() + i] = f.values[i * f.fields + j];
      if (bytes > 0xFFFFFFFFu / 2) return IoError("cloud too large for PCD binary_compressed (4 GiB block limit)");
      std::string packed(bytes + bytes / 2 + 64, '\0');
      const unsigned n = bytes == 0 ? 0 : lzf_compress(soa.data(), static_cast<unsigned>(bytes), &packed[0],
                                                        static_cast<unsigned>(packed.size()));
      if (bytes > 0 && n == 0) return Internal("LZF compression failed");
      const std::uint32_t sizes[2] = {n, static_cast<std::uint32_t>(bytes)};
      out.append(reinterpret_cast<const char*>(sizes), 8);
      out.append(packed.data(), n);
      return out;
    }
    default:
      return Internal("EncodePcd: not a PCD format");
  }
}

std::string EncodePly(const PointCloud& c, bool ascii) {
  std::string out = std::string("ply\nformat ") + (ascii ? "ascii" : "binary_little_endian") +
                    " 1.0\ncomment written by the superquadric grasping toolkit\nelement vertex " +
                    std::to_string(c.size()) + "\nproperty float x\nproperty float y\nproperty float z\n";
  if (c.has_rgb()) out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  for (const auto& e : c.extra_names) out += "property float " + e + "\n";
  out += "end_header\n";
  const std::size_t k = c.extra_names.size();
  for (std::size_t i = 0; i < c.size(); ++i) {
    const float xyz[3] = {static_cast<float>(c.points[i].x()), static_cast<float>(c.points[i].y()),
                          static_cast<float>(c.points[i].z())};
    const unsigned char rgb[3] = {static_cast<unsigned char>((c.has_rgb() ? c.rgb[i] : 0) >> 16),
                                  static_cast<unsigned char>((c.has_rgb() ? c.rgb[i] : 0) >> 8),
                                  static_cast<unsigned char>(c.has_rgb() ? c.rgb[i] : 0)};
    if (ascii) {
      for (int j = 0; j < 3; ++j) {
        if (j) out.push_back(' ');
        AppendFloatText(&out, xyz[j]);
      }
      if (c.has_rgb()) out += " " + std::to_string(rgb[0]) + " " + std::to_string(rgb[1]) + " " + std::to_string(rgb[2]);
      for (std::size_t e = 0; e < k; ++e) {
        out.push_back(' ');
        AppendFloatText(&out, c.extra[i * k + e]);
      }
      out.push_back('\n');
    } else {
      out.append(reinterpret_cast<const char*>(xyz), 12);  // little-endian hosts (x86, ARM)
      if (c.has_rgb()) out.append(reinterpret_cast<const char*>(rgb), 3);
      for (std::size_t e = 0; e < k; ++e) out.append(reinterpret_cast<const char*>(&c.extra[i * k + e]), 4);
    }
  }
  return out;
}

}  // namespace sq::internal
