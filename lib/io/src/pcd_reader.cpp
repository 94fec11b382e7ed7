// PCD v0.5-0.7 reader (ascii, binary, binary_compressed); see cloud_readers.h for why it is
// written here rather than taken from PCL.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include <lzf.h>

#include "cloud_readers.h"
#include "field_table.h"

namespace sq::internal {
namespace {

struct PcdField {
  std::string name;
  ScalarType type = ScalarType::kFloat32;
  std::size_t size = 4;
  std::size_t count = 1;
  std::size_t offset = 0;  // within a binary point record
};

bool TypeFor(char letter, std::size_t size, ScalarType* out) {
  switch (letter) {
    case 'I': *out = size == 1 ? ScalarType::kInt8 : size == 2 ? ScalarType::kInt16 : ScalarType::kInt32; return size == 1 || size == 2 || size == 4;
    case 'U': *out = size == 1 ? ScalarType::kUInt8 : size == 2 ? ScalarType::kUInt16 : ScalarType::kUInt32; return size == 1 || size == 2 || size == 4;
    case 'F': *out = size == 4 ? ScalarType::kFloat32 : ScalarType::kFloat64; return size == 4 || size == 8;
    default: return false;
  }
}

bool IsPackedRgb(const PcdField& f) { return (f.name == "rgb" || f.name == "rgba") && f.size == 4 && f.count == 1; }

// Raw 4 bytes of a packed colour, whatever TYPE says.
double PackedBits(const unsigned char* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return static_cast<double>(v);
}

}  // namespace

Expected<ParsedCloud> ParsePcd(const std::string& bytes, const std::string& name, std::size_t max_points) {
  std::vector<PcdField> fields;
  std::vector<std::string> sizes, types, counts;
  std::uint64_t width = 0, height = 1, points = 0;
  bool have_width = false, have_points = false;
  std::string data_kind;
  std::optional<Eigen::Vector3d> sensor_origin;
  std::size_t pos = 0, line_no = 0;
  auto bad = [&](const std::string& what) {
    return InvalidInput(name + ": PCD header line " + std::to_string(line_no) + ": " + what);
  };
  const std::uint64_t kMaxFields = 1024, kMaxCount = 1 << 20;
  while (pos < bytes.size() && data_kind.empty()) {
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) end = bytes.size();
    const std::string line = bytes.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    const auto words = SplitWords(line);
    if (words.empty() || words[0][0] == '#') continue;
    const std::string& key = words[0];
    const std::vector<std::string> args(words.begin() + 1, words.end());
    if (key == "VERSION") continue;
    if (key == "VIEWPOINT") {
      // tx ty tz qw qx qy qz: the sensor's pose in the cloud's frame; the translation is kept.
      double v[7];
      bool ok = args.size() == 7;
      for (std::size_t i = 0; ok && i < 7; ++i) {
        char* end = nullptr;
        v[i] = std::strtod(args[i].c_str(), &end);
        ok = end != args[i].c_str() && *end == '\0' && std::isfinite(v[i]);
      }
      if (!ok) return bad("VIEWPOINT: expected 7 finite numbers (tx ty tz qw qx qy qz)");
      sensor_origin = Eigen::Vector3d(v[0], v[1], v[2]);
      continue;
    }
    if (key == "FIELDS" || key == "COLUMNS") {
      if (args.empty() || args.size() > kMaxFields) return bad("FIELDS: expected 1 to 1024 names");
      fields.clear();
      for (const auto& a : args) fields.push_back(PcdField{a});
    } else if (key == "SIZE") {
      sizes = args;
    } else if (key == "TYPE") {
      types = args;
    } else if (key == "COUNT") {
      counts = args;
    } else if (key == "WIDTH") {
      if (args.size() != 1 || !ParseCount(args[0], max_points, &width)) return bad("WIDTH: expected a point count up to the limit of " + std::to_string(max_points));
      have_width = true;
    } else if (key == "HEIGHT") {
      if (args.size() != 1 || !ParseCount(args[0], max_points, &height) || height == 0) return bad("HEIGHT: expected a positive row count");
    } else if (key == "POINTS") {
      if (args.size() != 1 || !ParseCount(args[0], max_points, &points)) return bad("POINTS: expected a point count up to the limit of " + std::to_string(max_points));
      have_points = true;
    } else if (key == "DATA") {
      if (args.size() != 1 || (args[0] != "ascii" && args[0] != "binary" && args[0] != "binary_compressed"))
        return bad("DATA: expected ascii, binary or binary_compressed");
      data_kind = args[0];
    } else {
      return bad("unknown header key '" + key.substr(0, 40) + "'");
    }
  }
  if (data_kind.empty()) return InvalidInput(name + ": PCD header has no DATA line");
  if (fields.empty()) return InvalidInput(name + ": PCD header has no FIELDS line");
  if (sizes.size() != fields.size() || types.size() != fields.size())
    return InvalidInput(name + ": PCD header: FIELDS, SIZE and TYPE must list the same number of entries");
  if (!counts.empty() && counts.size() != fields.size())
    return InvalidInput(name + ": PCD header: COUNT must list one entry per field");
  std::size_t point_step = 0;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    std::uint64_t size = 0, count = 1;
    if (!ParseCount(sizes[i], 8, &size) || types[i].size() != 1 || !TypeFor(types[i][0], size, &fields[i].type))
      return InvalidInput(name + ": PCD header: field '" + fields[i].name.substr(0, 40) + "' has an invalid SIZE/TYPE");
    if (!counts.empty() && (!ParseCount(counts[i], kMaxCount, &count) || count == 0))
      return InvalidInput(name + ": PCD header: field '" + fields[i].name.substr(0, 40) + "' has an invalid COUNT");
    fields[i].size = size;
    fields[i].count = count;
    fields[i].offset = point_step;
    point_step += size * count;
  }
  if (!have_width) width = points;
  if (!have_points) points = width * height;
  if (width * height != points)
    return InvalidInput(name + ": PCD header: WIDTH x HEIGHT = " + std::to_string(width * height) +
                        " but POINTS = " + std::to_string(points));
  const std::size_t n = points;

  const unsigned char* body = reinterpret_cast<const unsigned char*>(bytes.data()) + std::min(pos, bytes.size());
  const std::size_t available = pos < bytes.size() ? bytes.size() - pos : 0;
  // Check the declared size against the bytes present before allocating anything for it.
  std::size_t values_per_point = 0;
  for (const auto& f : fields) values_per_point += f.count;
  if (data_kind == "ascii" && n > 0 && available < n * values_per_point * 2 - 1)
    return InvalidInput(name + ": truncated PCD: the header declares " + std::to_string(n) +
                        " points but the ascii data is too short to hold them");
  if (data_kind == "binary" && available < static_cast<std::uint64_t>(n) * point_step)
    return InvalidInput(name + ": truncated PCD: the header declares " + std::to_string(n) + " points (" +
                        std::to_string(static_cast<std::uint64_t>(n) * point_step) +
                        " bytes) but the binary data holds " + std::to_string(available));

  std::vector<FieldColumn> columns;
  std::vector<std::size_t> kept;  // index into fields of each column
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (fields[i].count != 1) continue;
    FieldColumn c;
    c.name = fields[i].name;
    c.type = fields[i].type;
    c.packed_rgb = IsPackedRgb(fields[i]);
    c.values.resize(n);
    columns.push_back(std::move(c));
    kept.push_back(i);
  }

  ParsedCloud out;
  if (data_kind == "ascii") {
    out.format = CloudFormat::kPcdAscii;
    const char* s = reinterpret_cast<const char*>(body);
    const char* end = s + available;
    std::string token;
    for (std::size_t p = 0; p < n; ++p) {
      std::size_t col = 0;
      for (std::size_t f = 0; f < fields.size(); ++f) {
        for (std::size_t k = 0; k < fields[f].count; ++k) {
          double v = 0.0;
          const AsciiToken got = NextAsciiNumber(&s, end, &token, &v);
          if (got == AsciiToken::kEnd)
            return InvalidInput(name + ": truncated PCD: the header declares " + std::to_string(n) +
                                " points but the data ends in point " + std::to_string(p + 1));
          if (got == AsciiToken::kNotANumber)
            return InvalidInput(name + ": PCD data, point " + std::to_string(p + 1) + ": '" + token.substr(0, 40) +
                                "' is not a number");
          if (fields[f].count == 1 && k == 0) {
            FieldColumn& c = columns[col++];
            if (c.packed_rgb && c.type == ScalarType::kFloat32) {
              const float fv = static_cast<float>(v);
              std::uint32_t bits;
              std::memcpy(&bits, &fv, 4);
              c.values[p] = bits;
            } else {
              c.values[p] = v;
            }
          }
        }
      }
    }
  } else {
    const std::uint64_t total = static_cast<std::uint64_t>(n) * point_step;
    std::string decompressed;
    const unsigned char* data = body;
    if (data_kind == "binary") {
      out.format = CloudFormat::kPcdBinary;
    } else {
      out.format = CloudFormat::kPcdBinaryCompressed;
      if (available < 8) return InvalidInput(name + ": truncated PCD: no compressed block sizes");
      std::uint32_t compressed_size, uncompressed_size;
      std::memcpy(&compressed_size, body, 4);
      std::memcpy(&uncompressed_size, body + 4, 4);
      if (uncompressed_size != total)
        return InvalidInput(name + ": PCD binary_compressed: the block decompresses to " + std::to_string(uncompressed_size) +
                            " bytes but the header declares " + std::to_string(total));
      if (compressed_size > available - 8)
        return InvalidInput(name + ": truncated PCD: the compressed block is shorter than its declared size");
      // LZF expands at most about 33x (a 3-byte back reference yields 264 bytes); a larger claim is a
      // lie, refused before allocating for it.
      if (total > static_cast<std::uint64_t>(compressed_size) * 100 + 64)
        return InvalidInput(name + ": PCD binary_compressed: the declared size is impossible for the compressed block");
      if (total > 0) {
        decompressed.resize(total);
        const unsigned got = lzf_decompress(body + 8, compressed_size, &decompressed[0], uncompressed_size);
        if (got != total) return InvalidInput(name + ": PCD binary_compressed: corrupt compressed data");
      }
      data = reinterpret_cast<const unsigned char*>(decompressed.data());
    }
    const bool soa = data_kind == "binary_compressed";  // compressed data is stored field by field
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const PcdField& f = fields[kept[c]];
      for (std::size_t p = 0; p < n; ++p) {
        const unsigned char* at = soa ? data + f.offset * n + p * f.size * f.count : data + p * point_step + f.offset;
        columns[c].values[p] = columns[c].packed_rgb ? PackedBits(at) : ReadScalar(at, f.type);
      }
    }
  }
  auto cloud = CloudFromColumns(columns, n, name);
  if (!cloud.ok()) return cloud.status();
  out.cloud = std::move(cloud).value();
  out.cloud.sensor_origin = sensor_origin;
  out.cloud.width = static_cast<std::uint32_t>(width);
  out.cloud.height = static_cast<std::uint32_t>(height);
  return out;
}

}  // namespace sq::internal
