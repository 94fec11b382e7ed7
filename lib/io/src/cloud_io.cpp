#include "sq/io/cloud_io.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>


#include "cloud_readers.h"
#include "field_table.h"
#include "cloud_writers.h"
#include "sq/io/file_io.h"

namespace sq {
namespace {

enum class ContentKind { kPcd, kPly, kJson, kText, kEmpty };

ContentKind DetectContent(const std::string& bytes) {
  std::size_t i = 0;
  while (i < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[i]))) ++i;
  if (i == bytes.size()) return ContentKind::kEmpty;
  if (bytes.compare(0, 3, "ply") == 0 && bytes.size() > 3 && (bytes[3] == '\n' || bytes[3] == '\r'))
    return ContentKind::kPly;
  const char* pcd_keys[] = {"# .PCD", "VERSION", "FIELDS"};
  for (const char* key : pcd_keys)
    if (bytes.compare(i, std::strlen(key), key) == 0) return ContentKind::kPcd;
  if (bytes[i] == '{' || bytes[i] == '[') return ContentKind::kJson;
  return ContentKind::kText;
}

// Reads "x y z [more]" lines. Lines starting with '#' and blank lines are skipped. Every data line
// must have the same number of columns (at least 3). Six or seven columns whose 4th-6th values
// are all in [0, 255] are read as r g b [a] (the iCub clouds); other extra columns become fields
// c3, c4, ...
Expected<PointCloud> ParseText(const std::string& bytes, const std::string& name, std::size_t max_points) {
  std::vector<double> values;
  std::size_t columns = 0, rows = 0, line_no = 0, pos = 0;
  while (pos < bytes.size()) {
    ++line_no;
    std::string line = internal::NextLine(bytes, &pos);
    if (line.find('\0') != std::string::npos)
      return InvalidInput(name + ": line " + std::to_string(line_no) + ": binary data in a text cloud");
    std::size_t first = line.find_first_not_of(" \t\r,;");
    if (first == std::string::npos || line[first] == '#') continue;
    for (char& c : line)
      if (c == ',' || c == ';') c = ' ';
    const char* s = line.c_str();
    std::size_t count = 0;
    while (true) {
      while (*s == ' ' || *s == '\t' || *s == '\r') ++s;
      if (*s == '\0') break;
      char* next = nullptr;
      const double v = std::strtod(s, &next);
      if (next == s) {
        std::string token(s, std::strcspn(s, " \t\r"));
        return InvalidInput(name + ": line " + std::to_string(line_no) + ": '" + token.substr(0, 40) +
                            "' is not a number (expected columns x y z [...])");
      }
      values.push_back(v);
      ++count;
      s = next;
    }
    if (columns == 0) {
      if (count < 3)
        return InvalidInput(name + ": line " + std::to_string(line_no) + ": " + std::to_string(count) +
                            " columns, expected at least 3 (x y z)");
      columns = count;
    } else if (count != columns) {
      return InvalidInput(name + ": line " + std::to_string(line_no) + ": " + std::to_string(count) +
                          " columns, but the first data line has " + std::to_string(columns));
    }
    if (++rows > max_points) return InvalidInput(name + ": more than " + std::to_string(max_points) + " points");
  }
  PointCloud cloud;
  cloud.points.resize(rows);
  bool colour = columns == 6 || columns == 7;
  for (std::size_t r = 0; colour && r < rows; ++r)
    for (std::size_t c = 3; c < 6; ++c) {
      const double v = values[r * columns + c];
      if (!(v >= 0.0 && v <= 255.0)) colour = false;
    }
  const std::size_t first_extra = colour ? 6 : 3;
  for (std::size_t c = first_extra; c < columns; ++c)
    cloud.extra_names.push_back(colour && c == 6 ? std::string("alpha") : "c" + std::to_string(c));
  if (colour) cloud.rgb.resize(rows);
  cloud.extra.reserve(rows * (columns - first_extra));
  for (std::size_t r = 0; r < rows; ++r) {
    const double* row = &values[r * columns];
    cloud.points[r] = Eigen::Vector3d(row[0], row[1], row[2]);
    if (colour)
      cloud.rgb[r] = (std::uint32_t(std::lround(row[3])) << 16) | (std::uint32_t(std::lround(row[4])) << 8) |
                     std::uint32_t(std::lround(row[5]));
    for (std::size_t c = first_extra; c < columns; ++c) cloud.extra.push_back(static_cast<float>(row[c]));
  }
  cloud.width = static_cast<std::uint32_t>(rows);
  return cloud;
}

std::string EncodeText(const PointCloud& cloud) {
  std::string out;
  out.reserve(cloud.size() * 40);
  char line[160];
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud.points[i];
    int n = std::snprintf(line, sizeof line, "%.9g %.9g %.9g", p.x(), p.y(), p.z());
    if (cloud.has_rgb())
      n += std::snprintf(line + n, sizeof line - n, " %u %u %u", (cloud.rgb[i] >> 16) & 255u, (cloud.rgb[i] >> 8) & 255u,
                         cloud.rgb[i] & 255u);
    out.append(line, n);
    out.push_back('\n');
  }
  return out;
}

Expected<CloudReadResult> Finish(Expected<CloudReadResult> r, const CloudReadOptions& options) {
  if (!r.ok()) return r;
  r->points_in_file = r->cloud.size();
  if (!options.keep_non_finite) r->non_finite_dropped = r->cloud.DropNonFinite();
  return r;
}

}  // namespace

Expected<CloudFormat> ParseCloudFormat(const std::string& name) {
  if (name == "auto") return CloudFormat::kAuto;
  if (name == "pcd" || name == "pcd-binary") return CloudFormat::kPcdBinary;
  if (name == "pcd-ascii") return CloudFormat::kPcdAscii;
  if (name == "pcd-compressed" || name == "pcd-binary-compressed") return CloudFormat::kPcdBinaryCompressed;
  if (name == "ply" || name == "ply-binary") return CloudFormat::kPlyBinary;
  if (name == "ply-ascii") return CloudFormat::kPlyAscii;
  if (name == "txt" || name == "text") return CloudFormat::kText;
  return InvalidArgument("unknown cloud format '" + name +
                         "' (expected pcd, pcd-ascii, pcd-compressed, ply, ply-ascii or txt)");
}

const char* CloudFormatName(CloudFormat f) {
  switch (f) {
    case CloudFormat::kAuto: return "auto";
    case CloudFormat::kPcdAscii: return "pcd-ascii";
    case CloudFormat::kPcdBinary: return "pcd-binary";
    case CloudFormat::kPcdBinaryCompressed: return "pcd-compressed";
    case CloudFormat::kPlyAscii: return "ply-ascii";
    case CloudFormat::kPlyBinary: return "ply-binary";
    case CloudFormat::kText: return "txt";
  }
  return "unknown";
}

CloudFormat CloudFormatForPath(const std::string& path, CloudFormat fallback) {
  auto ends_with = [&path](const char* ext) {
    const std::size_t n = std::strlen(ext);
    if (path.size() < n) return false;
    for (std::size_t i = 0; i < n; ++i)
      if (std::tolower(static_cast<unsigned char>(path[path.size() - n + i])) != ext[i]) return false;
    return true;
  };
  if (ends_with(".pcd")) return CloudFormat::kPcdBinary;
  if (ends_with(".ply")) return CloudFormat::kPlyBinary;
  if (ends_with(".txt") || ends_with(".xyz")) return CloudFormat::kText;
  return fallback;
}

Expected<CloudReadResult> ParseCloud(const std::string& bytes, const std::string& name,
                                     const CloudReadOptions& options) {
  const ContentKind kind = DetectContent(bytes);
  switch (kind) {
    case ContentKind::kEmpty: return InvalidInput(name + ": empty input, expected a point cloud");
    case ContentKind::kJson: return InvalidInput(name + ": is a JSON document, expected a point cloud (PCD, PLY or text)");
    case ContentKind::kText: {
      auto cloud = ParseText(bytes, name, options.max_points);
      if (!cloud.ok()) return cloud.status();
      CloudReadResult r;
      r.cloud = std::move(cloud).value();
      r.format = CloudFormat::kText;
      return Finish(std::move(r), options);
    }
    case ContentKind::kPcd:
    case ContentKind::kPly: {
      auto parsed = kind == ContentKind::kPcd ? internal::ParsePcd(bytes, name, options.max_points)
                                              : internal::ParsePly(bytes, name, options.max_points);
      if (!parsed.ok()) return parsed.status();
      CloudReadResult r;
      r.cloud = std::move(parsed->cloud);
      r.format = parsed->format;
      return Finish(std::move(r), options);
    }
  }
  return Internal("unreachable");
}

Expected<CloudReadResult> ReadCloud(const std::string& path, const CloudReadOptions& options) {
  // No cloud within the point limit needs more than 128 bytes per point (text lines with colour
  // and normals are about 100); stdin is cut off there too instead of being read to its end.
  constexpr std::size_t kMaxBytesPerPoint = 128;
  const std::size_t max_bytes = options.max_points > (std::size_t(1) << 56) / kMaxBytesPerPoint
                                    ? std::size_t(1) << 56
                                    : options.max_points * kMaxBytesPerPoint;
  auto bytes = ReadFileBytes(path, max_bytes);
  if (!bytes.ok()) return bytes.status();
  return ParseCloud(*bytes, DisplayName(path), options);
}

Expected<std::string> EncodeCloud(const PointCloud& cloud, CloudFormat format) {
  switch (format) {
    case CloudFormat::kText: return EncodeText(cloud);
    case CloudFormat::kPlyAscii: return internal::EncodePly(cloud, true);
    case CloudFormat::kPlyBinary: return internal::EncodePly(cloud, false);
    case CloudFormat::kAuto: return internal::EncodePcd(cloud, CloudFormat::kPcdBinary);
    default: return internal::EncodePcd(cloud, format);
  }
}

Status WriteCloud(const PointCloud& cloud, const std::string& path, CloudFormat format) {
  if (format == CloudFormat::kAuto) format = CloudFormatForPath(path);
  auto bytes = EncodeCloud(cloud, format);
  if (!bytes.ok()) return bytes.status().WithContext(path == "-" ? "stdout" : path);
  return WriteFileAtomically(path, *bytes);
}

}  // namespace sq
