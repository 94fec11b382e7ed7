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

// The header's lines as read, up to and including DATA.
struct PcdHeaderLines {
  std::vector<std::string> fields, sizes, types, counts;
  std::uint64_t width = 0, height = 1, points = 0;
  bool have_width = false, have_points = false;
  std::string data_kind;  // ascii, binary or binary_compressed; empty without a DATA line
  std::optional<Eigen::Vector3d> sensor_origin;
  std::size_t data_offset = 0;  // the first byte after the DATA line
};

const std::uint64_t kMaxFields = 1024, kMaxCount = 1 << 20;

// Every header line up to DATA, each key's arguments checked on their own.
Expected<PcdHeaderLines> ReadPcdHeaderLines(const std::string& bytes, const std::string& name, std::size_t max_points) {
  PcdHeaderLines h;
  std::size_t pos = 0, line_no = 0;
  auto bad = [&](const std::string& what) {
    return InvalidInput(name + ": PCD header line " + std::to_string(line_no) + ": " + what);
  };
  while (pos < bytes.size() && h.data_kind.empty()) {
    const std::string line = NextLine(bytes, &pos);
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
      h.sensor_origin = Eigen::Vector3d(v[0], v[1], v[2]);
      continue;
    }
    if (key == "FIELDS" || key == "COLUMNS") {
      if (args.empty() || args.size() > kMaxFields) return bad("FIELDS: expected 1 to 1024 names");
      h.fields = args;
    } else if (key == "SIZE") {
      h.sizes = args;
    } else if (key == "TYPE") {
      h.types = args;
    } else if (key == "COUNT") {
      h.counts = args;
    } else if (key == "WIDTH") {
      if (args.size() != 1 || !ParseCount(args[0], max_points, &h.width))
        return bad("WIDTH: expected a point count up to the limit of " + std::to_string(max_points));
      h.have_width = true;
    } else if (key == "HEIGHT") {
      if (args.size() != 1 || !ParseCount(args[0], max_points, &h.height) || h.height == 0)
        return bad("HEIGHT: expected a positive row count");
    } else if (key == "POINTS") {
      if (args.size() != 1 || !ParseCount(args[0], max_points, &h.points))
        return bad("POINTS: expected a point count up to the limit of " + std::to_string(max_points));
      h.have_points = true;
    } else if (key == "DATA") {
      if (args.size() != 1 || (args[0] != "ascii" && args[0] != "binary" && args[0] != "binary_compressed"))
        return bad("DATA: expected ascii, binary or binary_compressed");
      h.data_kind = args[0];
    } else {
      return bad("unknown header key '" + key.substr(0, 40) + "'");
    }
  }
  h.data_offset = pos;
  return h;
}

// The header as a whole: the fields' types and byte layout, and the point counts reconciled
// (WIDTH defaults to POINTS, POINTS to WIDTH x HEIGHT).
struct PcdHeader {
  std::vector<PcdField> fields;
  std::size_t point_step = 0;  // bytes per binary point record
  std::uint64_t width = 0, height = 1, points = 0;
  std::string data_kind;
  std::optional<Eigen::Vector3d> sensor_origin;
  std::size_t data_offset = 0;
};

Expected<PcdHeader> LayOutPcdHeader(const PcdHeaderLines& lines, const std::string& name) {
  if (lines.data_kind.empty()) return InvalidInput(name + ": PCD header has no DATA line");
  if (lines.fields.empty()) return InvalidInput(name + ": PCD header has no FIELDS line");
  if (lines.sizes.size() != lines.fields.size() || lines.types.size() != lines.fields.size())
    return InvalidInput(name + ": PCD header: FIELDS, SIZE and TYPE must list the same number of entries");
  if (!lines.counts.empty() && lines.counts.size() != lines.fields.size())
    return InvalidInput(name + ": PCD header: COUNT must list one entry per field");
  PcdHeader h;
  for (const auto& a : lines.fields) h.fields.push_back(PcdField{a});
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    PcdField& f = h.fields[i];
    std::uint64_t size = 0, count = 1;
    if (!ParseCount(lines.sizes[i], 8, &size) || lines.types[i].size() != 1 ||
        !TypeFor(lines.types[i][0], size, &f.type))
      return InvalidInput(name + ": PCD header: field '" + f.name.substr(0, 40) + "' has an invalid SIZE/TYPE");
    if (!lines.counts.empty() && (!ParseCount(lines.counts[i], kMaxCount, &count) || count == 0))
      return InvalidInput(name + ": PCD header: field '" + f.name.substr(0, 40) + "' has an invalid COUNT");
    f.size = size;
    f.count = count;
    f.offset = h.point_step;
    h.point_step += size * count;
  }
  h.width = lines.have_width ? lines.width : lines.points;
  h.points = lines.have_points ? lines.points : h.width * lines.height;
  h.height = lines.height;
  if (h.width * h.height != h.points)
    return InvalidInput(name + ": PCD header: WIDTH x HEIGHT = " + std::to_string(h.width * h.height) +
                        " but POINTS = " + std::to_string(h.points));
  h.data_kind = lines.data_kind;
  h.sensor_origin = lines.sensor_origin;
  h.data_offset = lines.data_offset;
  return h;
}

// The declared size against the bytes present, before anything is allocated for it.
Status CheckPcdDataSize(const PcdHeader& h, std::size_t n, std::size_t available, const std::string& name) {
  std::size_t values_per_point = 0;
  for (const auto& f : h.fields) values_per_point += f.count;
  if (h.data_kind == "ascii" && n > 0 && available < n * values_per_point * 2 - 1)
    return InvalidInput(name + ": truncated PCD: the header declares " + std::to_string(n) +
                        " points but the ascii data is too short to hold them");
  if (h.data_kind == "binary" && available < static_cast<std::uint64_t>(n) * h.point_step)
    return InvalidInput(name + ": truncated PCD: the header declares " + std::to_string(n) + " points (" +
                        std::to_string(static_cast<std::uint64_t>(n) * h.point_step) +
                        " bytes) but the binary data holds " + std::to_string(available));
  return Status::Ok();
}

// One column of n values per single-valued field (COUNT 1); kept[c] is column c's field index.
std::vector<FieldColumn> MakePcdColumns(const PcdHeader& h, std::size_t n, std::vector<std::size_t>* kept) {
  std::vector<FieldColumn> columns;
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    if (h.fields[i].count != 1) continue;
    FieldColumn c;
    c.name = h.fields[i].name;
    c.type = h.fields[i].type;
    c.packed_rgb = IsPackedRgb(h.fields[i]);
    c.values.resize(n);
    columns.push_back(std::move(c));
    kept->push_back(i);
  }
  return columns;
}

// DATA ascii: n points of whitespace-separated numbers, every value of every field; the
// single-valued ones go into the columns (a packed colour as the bits of its float).
Status ReadPcdAscii(const PcdHeader& h, const unsigned char* body, std::size_t available, std::size_t n,
                    const std::string& name, std::vector<FieldColumn>* columns) {
  const char* s = reinterpret_cast<const char*>(body);
  const char* end = s + available;
  std::string token;
  for (std::size_t p = 0; p < n; ++p) {
    std::size_t col = 0;
    for (std::size_t f = 0; f < h.fields.size(); ++f) {
      for (std::size_t k = 0; k < h.fields[f].count; ++k) {
        double v = 0.0;
        const AsciiToken got = NextAsciiNumber(&s, end, &token, &v);
        if (got == AsciiToken::kEnd)
          return InvalidInput(name + ": truncated PCD: the header declares " + std::to_string(n) +
                              " points but the data ends in point " + std::to_string(p + 1));
        if (got == AsciiToken::kNotANumber)
          return InvalidInput(name + ": PCD data, point " + std::to_string(p + 1) + ": '" + token.substr(0, 40) +
                              "' is not a number");
        if (h.fields[f].count == 1 && k == 0) {
          FieldColumn& c = (*columns)[col++];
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
  return Status::Ok();
}

// DATA binary_compressed: the two block sizes, then one LZF block that must decompress to exactly
// `total` bytes (the records of every point) into *decompressed.
Status DecompressPcd(const unsigned char* body, std::size_t available, std::uint64_t total, const std::string& name,
                     std::string* decompressed) {
  if (available < 8) return InvalidInput(name + ": truncated PCD: no compressed block sizes");
  std::uint32_t compressed_size, uncompressed_size;
  std::memcpy(&compressed_size, body, 4);
  std::memcpy(&uncompressed_size, body + 4, 4);
  if (uncompressed_size != total)
    return InvalidInput(name + ": PCD binary_compressed: the block decompresses to " +
                        std::to_string(uncompressed_size) + " bytes but the header declares " + std::to_string(total));
  if (compressed_size > available - 8)
    return InvalidInput(name + ": truncated PCD: the compressed block is shorter than its declared size");
  // LZF expands at most about 33x (a 3-byte back reference yields 264 bytes); a larger claim is a
  // lie, refused before allocating for it.
  if (total > static_cast<std::uint64_t>(compressed_size) * 100 + 64)
    return InvalidInput(name + ": PCD binary_compressed: the declared size is impossible for the compressed block");
  if (total > 0) {
    decompressed->resize(total);
    const unsigned got = lzf_decompress(body + 8, compressed_size, &(*decompressed)[0], uncompressed_size);
    if (got != total) return InvalidInput(name + ": PCD binary_compressed: corrupt compressed data");
  }
  return Status::Ok();
}

// DATA binary (point records) or binary_compressed (decompressed, field by field): the
// single-valued fields into the columns (a packed colour as its raw bits).
Status ReadPcdBinary(const PcdHeader& h, const unsigned char* body, std::size_t available, std::size_t n,
                     const std::vector<std::size_t>& kept, const std::string& name,
                     std::vector<FieldColumn>* columns) {
  const std::uint64_t total = static_cast<std::uint64_t>(n) * h.point_step;
  std::string decompressed;
  const unsigned char* data = body;
  if (h.data_kind != "binary") {
    SQ_RETURN_IF_ERROR(DecompressPcd(body, available, total, name, &decompressed));
    data = reinterpret_cast<const unsigned char*>(decompressed.data());
  }
  const bool soa = h.data_kind == "binary_compressed";  // compressed data is stored field by field
  for (std::size_t c = 0; c < columns->size(); ++c) {
    const PcdField& f = h.fields[kept[c]];
    FieldColumn& column = (*columns)[c];
    for (std::size_t p = 0; p < n; ++p) {
      const unsigned char* at = soa ? data + f.offset * n + p * f.size * f.count : data + p * h.point_step + f.offset;
      column.values[p] = column.packed_rgb ? PackedBits(at) : ReadScalar(at, f.type);
    }
  }
  return Status::Ok();
}

}  // namespace

Expected<ParsedCloud> ParsePcd(const std::string& bytes, const std::string& name, std::size_t max_points) {
  auto lines = ReadPcdHeaderLines(bytes, name, max_points);
  if (!lines.ok()) return lines.status();
  auto header = LayOutPcdHeader(*lines, name);
  if (!header.ok()) return header.status();
  const PcdHeader& h = *header;
  const std::size_t n = h.points;
  const std::size_t pos = h.data_offset;
  const unsigned char* body = reinterpret_cast<const unsigned char*>(bytes.data()) + std::min(pos, bytes.size());
  const std::size_t available = pos < bytes.size() ? bytes.size() - pos : 0;
  SQ_RETURN_IF_ERROR(CheckPcdDataSize(h, n, available, name));
  std::vector<std::size_t> kept;  // index into fields of each column
  std::vector<FieldColumn> columns = MakePcdColumns(h, n, &kept);

  ParsedCloud out;
  if (h.data_kind == "ascii") {
    out.format = CloudFormat::kPcdAscii;
    SQ_RETURN_IF_ERROR(ReadPcdAscii(h, body, available, n, name, &columns));
  } else {
    out.format = h.data_kind == "binary" ? CloudFormat::kPcdBinary : CloudFormat::kPcdBinaryCompressed;
    SQ_RETURN_IF_ERROR(ReadPcdBinary(h, body, available, n, kept, name, &columns));
  }
  auto cloud = CloudFromColumns(columns, n, name);
  if (!cloud.ok()) return cloud.status();
  out.cloud = std::move(cloud).value();
  out.cloud.sensor_origin = h.sensor_origin;
  out.cloud.width = static_cast<std::uint32_t>(h.width);
  out.cloud.height = static_cast<std::uint32_t>(h.height);
  return out;
}

}  // namespace sq::internal
