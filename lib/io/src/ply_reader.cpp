// PLY reader for the vertex element (ascii, binary_little_endian, binary_big_endian); see
// cloud_readers.h for why it is written here rather than taken from PCL. Elements before the
// vertices are skipped (their list properties included); elements after them are not read.
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "cloud_readers.h"
#include "field_table.h"

namespace sq::internal {
namespace {

bool PlyType(const std::string& t, ScalarType* out) {
  static const struct {
    const char* name;
    ScalarType type;
  } kTypes[] = {{"char", ScalarType::kInt8},     {"int8", ScalarType::kInt8},     {"uchar", ScalarType::kUInt8},
                {"uint8", ScalarType::kUInt8},   {"short", ScalarType::kInt16},   {"int16", ScalarType::kInt16},
                {"ushort", ScalarType::kUInt16}, {"uint16", ScalarType::kUInt16}, {"int", ScalarType::kInt32},
                {"int32", ScalarType::kInt32},   {"uint", ScalarType::kUInt32},   {"uint32", ScalarType::kUInt32},
                {"float", ScalarType::kFloat32}, {"float32", ScalarType::kFloat32}, {"double", ScalarType::kFloat64},
                {"float64", ScalarType::kFloat64}};
  for (const auto& k : kTypes)
    if (t == k.name) {
      *out = k.type;
      return true;
    }
  return false;
}

struct PlyProperty {
  std::string name;
  ScalarType type = ScalarType::kFloat32;
  bool is_list = false;
  ScalarType count_type = ScalarType::kUInt8;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

// Reads a stream of values, ascii tokens or binary scalars, with bounds checks.
class ValueReader {
 public:
  ValueReader(const unsigned char* data, std::size_t size, bool ascii, bool swap)
      : p_(data), end_(data + size), ascii_(ascii), swap_(swap) {}
  bool Next(ScalarType type, double* out) {
    if (ascii_) {
      const char* cursor = reinterpret_cast<const char*>(p_);
      const bool number =
          NextAsciiNumber(&cursor, reinterpret_cast<const char*>(end_), &token_, out) == AsciiToken::kNumber;
      p_ = reinterpret_cast<const unsigned char*>(cursor);
      return number;
    }
    const std::size_t n = ScalarSize(type);
    if (static_cast<std::size_t>(end_ - p_) < n) return false;
    *out = ReadScalar(p_, type, swap_);
    p_ += n;
    return true;
  }

 private:
  const unsigned char* p_;
  const unsigned char* end_;
  bool ascii_, swap_;
  std::string token_;
};

}  // namespace

Expected<ParsedCloud> ParsePly(const std::string& bytes, const std::string& name, std::size_t max_points) {
  std::vector<PlyElement> elements;
  std::string format;
  std::size_t pos = 0, line_no = 0;
  bool ended = false;
  auto bad = [&](const std::string& what) {
    return InvalidInput(name + ": PLY header line " + std::to_string(line_no) + ": " + what);
  };
  while (pos < bytes.size()) {
    const std::string line = NextLine(bytes, &pos);
    ++line_no;
    const auto w = SplitWords(line);
    if (line_no == 1) {
      if (w.size() != 1 || w[0] != "ply") return bad("expected 'ply'");
      continue;
    }
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "end_header") {
      ended = true;
      break;
    }
    if (w[0] == "format") {
      if (w.size() != 3 || (w[1] != "ascii" && w[1] != "binary_little_endian" && w[1] != "binary_big_endian"))
        return bad("format: expected ascii, binary_little_endian or binary_big_endian");
      format = w[1];
    } else if (w[0] == "element") {
      PlyElement e;
      if (w.size() != 3 || !ParseCount(w[2], std::uint64_t(1) << 40, &e.count)) return bad("element: expected a name and a count");
      e.name = w[1];
      if (elements.size() >= 64) return bad("too many elements");
      elements.push_back(e);
    } else if (w[0] == "property") {
      if (elements.empty()) return bad("property before any element");
      PlyProperty p;
      if (w.size() == 5 && w[1] == "list") {
        p.is_list = true;
        if (!PlyType(w[2], &p.count_type) || !PlyType(w[3], &p.type)) return bad("property list: unknown type");
        p.name = w[4];
      } else if (w.size() == 3) {
        if (!PlyType(w[1], &p.type)) return bad("property: unknown type '" + w[1].substr(0, 20) + "'");
        p.name = w[2];
      } else {
        return bad("property: expected 'property TYPE NAME' or 'property list TYPE TYPE NAME'");
      }
      if (elements.back().properties.size() >= 1024) return bad("too many properties");
      elements.back().properties.push_back(p);
    } else {
      return bad("unknown keyword '" + w[0].substr(0, 40) + "'");
    }
  }
  if (!ended) return InvalidInput(name + ": PLY header has no end_header line");
  if (format.empty()) return InvalidInput(name + ": PLY header has no format line");
  std::size_t vertex_index = elements.size();
  for (std::size_t i = 0; i < elements.size(); ++i)
    if (elements[i].name == "vertex") {
      vertex_index = i;
      break;
    }
  if (vertex_index == elements.size()) return InvalidInput(name + ": PLY file has no vertex element");
  const PlyElement& vertex = elements[vertex_index];
  if (vertex.count > max_points)
    return InvalidInput(name + ": PLY header declares " + std::to_string(vertex.count) + " vertices, more than the limit of " +
                        std::to_string(max_points));
  for (const auto& p : vertex.properties)
    if (p.is_list) return InvalidInput(name + ": PLY vertex element has a list property '" + p.name + "'");
  const bool ascii = format == "ascii";
  const std::size_t available = pos < bytes.size() ? bytes.size() - pos : 0;
  // Bound the allocation by what the bytes can hold: at least 2 bytes per ascii value, and the
  // exact record size in binary.
  std::size_t record = 0;
  for (const auto& p : vertex.properties) record += ascii ? 2 : ScalarSize(p.type);
  if (vertex.count > 0 && available + (ascii ? 1 : 0) < vertex.count * record)
    return InvalidInput(name + ": truncated PLY: the header declares " + std::to_string(vertex.count) +
                        " vertices but the data is too short to hold them");

  ValueReader reader(reinterpret_cast<const unsigned char*>(bytes.data()) + std::min(pos, bytes.size()), available, ascii,
                     format == "binary_big_endian");
  double v;
  // Skip the elements stored before the vertices.
  for (std::size_t e = 0; e < vertex_index; ++e) {
    for (std::uint64_t i = 0; i < elements[e].count; ++i)
      for (const auto& p : elements[e].properties) {
        if (!reader.Next(p.is_list ? p.count_type : p.type, &v))
          return InvalidInput(name + ": truncated PLY in element '" + elements[e].name + "'");
        if (p.is_list) {
          if (!(v >= 0.0) || v > 1e6) return InvalidInput(name + ": PLY list with an invalid length");
          for (std::uint64_t k = 0; k < static_cast<std::uint64_t>(v); ++k) {
            double item;
            if (!reader.Next(p.type, &item)) return InvalidInput(name + ": truncated PLY in element '" + elements[e].name + "'");
          }
        }
      }
  }
  const std::size_t n = vertex.count;
  std::vector<FieldColumn> columns(vertex.properties.size());
  for (std::size_t c = 0; c < columns.size(); ++c) {
    columns[c].name = vertex.properties[c].name;
    columns[c].type = vertex.properties[c].type;
    columns[c].values.resize(n);
  }
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t c = 0; c < columns.size(); ++c)
      if (!reader.Next(columns[c].type, &columns[c].values[i]))
        return InvalidInput(name + ": truncated or malformed PLY data at vertex " + std::to_string(i + 1));
  auto cloud = CloudFromColumns(columns, n, name);
  if (!cloud.ok()) return cloud.status();
  ParsedCloud out;
  out.cloud = std::move(cloud).value();
  out.format = ascii ? CloudFormat::kPlyAscii : CloudFormat::kPlyBinary;
  return out;
}

}  // namespace sq::internal
