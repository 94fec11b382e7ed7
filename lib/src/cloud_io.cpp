#include "sq/cloud_io.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include <sys/stat.h>

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include "sq/file_io.h"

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

// One field of a PCLPointCloud2 point, as double.
double ReadField(const std::uint8_t* p, std::uint8_t datatype) {
  switch (datatype) {
    case pcl::PCLPointField::INT8: { std::int8_t v; std::memcpy(&v, p, 1); return v; }
    case pcl::PCLPointField::UINT8: return *p;
    case pcl::PCLPointField::INT16: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
    case pcl::PCLPointField::UINT16: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
    case pcl::PCLPointField::INT32: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::UINT32: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::FLOAT32: { float v; std::memcpy(&v, p, 4); return v; }
    case pcl::PCLPointField::FLOAT64: { double v; std::memcpy(&v, p, 8); return v; }
    default: return std::nan("");
  }
}

Expected<PointCloud> FromPcl(const pcl::PCLPointCloud2& in, const std::string& name) {
  const pcl::PCLPointField* fx = nullptr;
  const pcl::PCLPointField* fy = nullptr;
  const pcl::PCLPointField* fz = nullptr;
  const pcl::PCLPointField* frgb = nullptr;
  std::vector<const pcl::PCLPointField*> extras;
  const std::size_t n = static_cast<std::size_t>(in.width) * in.height;
  for (const auto& f : in.fields) {
    const std::size_t size = pcl::getFieldSize(f.datatype);
    if (size == 0) return InvalidInput(name + ": field '" + f.name + "' has an unknown type");
    if (static_cast<std::size_t>(f.offset) + size * std::max<std::uint32_t>(f.count, 1) > in.point_step)
      return InvalidInput(name + ": field '" + f.name + "' lies outside the point record");
    if (f.name == "x") fx = &f;
    else if (f.name == "y") fy = &f;
    else if (f.name == "z") fz = &f;
    else if (f.name == "rgb" || f.name == "rgba") frgb = &f;
    else if (f.count == 1 && f.name != "_") extras.push_back(&f);
  }
  if (!fx || !fy || !fz) return InvalidInput(name + ": no x, y and z fields");
  if (in.data.size() < n * in.point_step)
    return InvalidInput(name + ": the data holds fewer points than the header declares (" + std::to_string(n) + ")");
  PointCloud cloud;
  cloud.width = in.width;
  cloud.height = in.height;
  cloud.points.resize(n);
  if (frgb) cloud.rgb.resize(n);
  for (const auto* f : extras) cloud.extra_names.push_back(f->name);
  cloud.extra.resize(n * extras.size());
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* rec = in.data.data() + i * in.point_step;
    cloud.points[i] = Eigen::Vector3d(ReadField(rec + fx->offset, fx->datatype), ReadField(rec + fy->offset, fy->datatype),
                                      ReadField(rec + fz->offset, fz->datatype));
    if (frgb) {
      std::uint32_t packed;
      std::memcpy(&packed, rec + frgb->offset, 4);
      cloud.rgb[i] = packed & 0x00FFFFFFu;
    }
    for (std::size_t j = 0; j < extras.size(); ++j)
      cloud.extra[i * extras.size() + j] = static_cast<float>(ReadField(rec + extras[j]->offset, extras[j]->datatype));
  }
  return cloud;
}

pcl::PCLPointCloud2 ToPcl(const PointCloud& cloud) {
  pcl::PCLPointCloud2 out;
  auto add = [&out](const std::string& name, std::uint8_t type) {
    pcl::PCLPointField f;
    f.name = name;
    f.offset = out.point_step;
    f.datatype = type;
    f.count = 1;
    out.fields.push_back(f);
    out.point_step += 4;
  };
  add("x", pcl::PCLPointField::FLOAT32);
  add("y", pcl::PCLPointField::FLOAT32);
  add("z", pcl::PCLPointField::FLOAT32);
  if (cloud.has_rgb()) add("rgb", pcl::PCLPointField::FLOAT32);  // PCL's packed-float convention
  for (const auto& e : cloud.extra_names) add(e, pcl::PCLPointField::FLOAT32);
  const bool organized = cloud.organized() && std::size_t(cloud.width) * cloud.height == cloud.size();
  out.width = organized ? cloud.width : static_cast<std::uint32_t>(cloud.size());
  out.height = organized ? cloud.height : 1;
  out.row_step = out.point_step * out.width;
  out.is_dense = true;
  for (const auto& p : cloud.points)
    if (!p.allFinite()) out.is_dense = false;
  out.data.resize(cloud.size() * out.point_step);
  const std::size_t k = cloud.extra_names.size();
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    std::uint8_t* rec = out.data.data() + i * out.point_step;
    const float xyz[3] = {static_cast<float>(cloud.points[i].x()), static_cast<float>(cloud.points[i].y()),
                          static_cast<float>(cloud.points[i].z())};
    std::memcpy(rec, xyz, 12);
    std::size_t off = 12;
    if (cloud.has_rgb()) {
      std::memcpy(rec + off, &cloud.rgb[i], 4);
      off += 4;
    }
    for (std::size_t j = 0; j < k; ++j, off += 4) std::memcpy(rec + off, &cloud.extra[i * k + j], 4);
  }
  return out;
}

// Reads "x y z [more]" lines. Lines starting with '#' and blank lines are skipped. Every data line
// must have the same number of columns (at least 3). Six or seven columns whose 4th-6th values
// are all in [0, 255] are read as r g b [a] (the iCub clouds); other extra columns become fields
// c3, c4, ...
Expected<PointCloud> ParseText(const std::string& bytes, const std::string& name, std::size_t max_points) {
  std::vector<double> values;
  std::size_t columns = 0, rows = 0, line_no = 0, pos = 0;
  while (pos < bytes.size()) {
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) end = bytes.size();
    ++line_no;
    std::string line = bytes.substr(pos, end - pos);
    pos = end + 1;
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

// PCL's readers take a file name; bytes from stdin go through a scratch file.
class ScratchFile {
 public:
  explicit ScratchFile(const std::string& suffix) : path_(MakeTemporaryPath(suffix)) {}
  ~ScratchFile() { std::remove(path_.c_str()); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

Expected<CloudReadResult> ReadWithPcl(ContentKind kind, const std::string& file, const std::string& name,
                                      std::size_t max_points) {
  pcl::PCLPointCloud2 blob;
  Eigen::Vector4f origin;
  Eigen::Quaternionf orientation;
  int rc = -1;
  CloudReadResult result;
  try {
    if (kind == ContentKind::kPcd) {
      pcl::PCDReader reader;
      int version = 0, data_type = 0;
      unsigned int data_idx = 0;
      pcl::PCLPointCloud2 header;
      if (reader.readHeader(file, header, origin, orientation, version, data_type, data_idx) != 0)
        return InvalidInput(name + ": malformed PCD header");
      result.format = data_type == 0   ? CloudFormat::kPcdAscii
                      : data_type == 1 ? CloudFormat::kPcdBinary
                                       : CloudFormat::kPcdBinaryCompressed;
      // PCL fills a truncated binary body with whatever the mapping holds; refuse it up front.
      const std::uint64_t declared = std::uint64_t(header.width) * header.height;
      if (declared > max_points)
        return InvalidInput(name + ": the header declares " + std::to_string(declared) + " points, more than the limit of " +
                            std::to_string(max_points));
      if (data_type == 1) {
        struct stat st {};
        const std::uint64_t need = std::uint64_t(data_idx) + declared * header.point_step;
        if (::stat(file.c_str(), &st) != 0 || std::uint64_t(st.st_size) < need)
          return InvalidInput(name + ": truncated PCD: the header declares " + std::to_string(declared) +
                              " points but the binary data is shorter");
      }
      rc = reader.read(file, blob, origin, orientation, version);
    } else {
      pcl::PLYReader reader;
      int version = 0;
      rc = reader.read(file, blob, origin, orientation, version);
      std::ifstream head(file, std::ios::binary);
      std::string first(256, '\0');
      head.read(&first[0], 256);
      result.format = first.find("format ascii") != std::string::npos ? CloudFormat::kPlyAscii : CloudFormat::kPlyBinary;
    }
  } catch (const std::exception& e) {
    return InvalidInput(name + ": " + e.what());
  }
  if (rc != 0)
    return InvalidInput(name + (kind == ContentKind::kPcd ? ": malformed or truncated PCD file"
                                                          : ": malformed or truncated PLY file"));
  auto cloud = FromPcl(blob, name);
  if (!cloud.ok()) return cloud.status();
  result.cloud = std::move(cloud).value();
  return result;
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
      ScratchFile scratch(kind == ContentKind::kPcd ? ".pcd" : ".ply");
      SQ_RETURN_IF_ERROR(WriteFileAtomically(scratch.path(), bytes).WithContext(name));
      return Finish(ReadWithPcl(kind, scratch.path(), name, options.max_points), options);
    }
  }
  return Internal("unreachable");
}

Expected<CloudReadResult> ReadCloud(const std::string& path, const CloudReadOptions& options) {
  auto bytes = ReadFileBytes(path);
  if (!bytes.ok()) return bytes.status();
  const std::string name = DisplayName(path);
  const ContentKind kind = DetectContent(*bytes);
  if (path != "-" && (kind == ContentKind::kPcd || kind == ContentKind::kPly))
    return Finish(ReadWithPcl(kind, path, name, options.max_points), options);  // no scratch copy needed
  return ParseCloud(*bytes, name, options);
}

Expected<std::string> EncodeCloud(const PointCloud& cloud, CloudFormat format) {
  if (format == CloudFormat::kAuto) format = CloudFormat::kPcdBinary;
  if (format == CloudFormat::kText) return EncodeText(cloud);
  const pcl::PCLPointCloud2 blob = ToPcl(cloud);
  ScratchFile scratch(".cloud");
  int rc = -1;
  try {
    const Eigen::Vector4f origin = Eigen::Vector4f::Zero();
    const Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
    switch (format) {
      case CloudFormat::kPcdAscii: rc = pcl::PCDWriter().writeASCII(scratch.path(), blob, origin, orientation, 8); break;
      case CloudFormat::kPcdBinary: rc = pcl::PCDWriter().writeBinary(scratch.path(), blob, origin, orientation); break;
      case CloudFormat::kPcdBinaryCompressed:
        rc = pcl::PCDWriter().writeBinaryCompressed(scratch.path(), blob, origin, orientation);
        break;
      case CloudFormat::kPlyAscii: rc = pcl::PLYWriter().writeASCII(scratch.path(), blob, origin, orientation, 8, false); break;
      case CloudFormat::kPlyBinary: rc = pcl::PLYWriter().writeBinary(scratch.path(), blob, origin, orientation, false); break;
      default: break;
    }
  } catch (const std::exception& e) {
    return IoError(std::string("encoding the cloud failed: ") + e.what());
  }
  if (rc != 0) return IoError(std::string("encoding the cloud as ") + CloudFormatName(format) + " failed");
  return ReadFileBytes(scratch.path());
}

Status WriteCloud(const PointCloud& cloud, const std::string& path, CloudFormat format) {
  if (format == CloudFormat::kAuto) format = CloudFormatForPath(path);
  auto bytes = EncodeCloud(cloud, format);
  if (!bytes.ok()) return bytes.status().WithContext(path == "-" ? "stdout" : path);
  return WriteFileAtomically(path, *bytes);
}

}  // namespace sq
