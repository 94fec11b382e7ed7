#include "field_table.h"

#include <algorithm>
#include <cmath>

namespace sq::internal {

double ReadScalar(const unsigned char* p, ScalarType t, bool swap) {
  unsigned char b[8];
  const std::size_t n = ScalarSize(t);
  if (swap) {
    for (std::size_t i = 0; i < n; ++i) b[i] = p[n - 1 - i];
  } else {
    std::memcpy(b, p, n);
  }
  switch (t) {
    case ScalarType::kInt8: { std::int8_t v; std::memcpy(&v, b, 1); return v; }
    case ScalarType::kUInt8: return b[0];
    case ScalarType::kInt16: { std::int16_t v; std::memcpy(&v, b, 2); return v; }
    case ScalarType::kUInt16: { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
    case ScalarType::kInt32: { std::int32_t v; std::memcpy(&v, b, 4); return v; }
    case ScalarType::kUInt32: { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
    case ScalarType::kFloat32: { float v; std::memcpy(&v, b, 4); return v; }
    case ScalarType::kFloat64: { double v; std::memcpy(&v, b, 8); return v; }
  }
  return std::nan("");
}

AsciiToken NextAsciiNumber(const char** cursor, const char* end, std::string* token, double* value) {
  const auto blank = [](char ch) { return ch == ' ' || ch == '\t' || ch == '\r' || ch == '\n'; };
  const char* s = *cursor;
  while (s < end && blank(*s)) ++s;
  if (s == end) {
    *cursor = s;
    return AsciiToken::kEnd;
  }
  const char* t = s;
  while (s < end && !blank(*s)) ++s;
  *cursor = s;
  // The token is copied so that strtod stops at its end: the data need not be NUL-terminated.
  token->assign(t, s);
  char* stop = nullptr;
  *value = std::strtod(token->c_str(), &stop);
  return stop != token->c_str() && *stop == '\0' ? AsciiToken::kNumber : AsciiToken::kNotANumber;
}

std::string NextLine(const std::string& bytes, std::size_t* pos) {
  std::size_t end = bytes.find('\n', *pos);
  if (end == std::string::npos) end = bytes.size();
  std::string line = bytes.substr(*pos, end - *pos);
  *pos = end + 1;
  return line;
}

std::vector<std::string> SplitWords(const std::string& line) {
  std::vector<std::string> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    if (j > i) words.push_back(line.substr(i, j - i));
    i = j;
  }
  return words;
}

bool ParseCount(const std::string& word, std::uint64_t max, std::uint64_t* out) {
  if (word.empty() || word.size() > 19) return false;
  std::uint64_t v = 0;
  for (char c : word) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + static_cast<std::uint64_t>(c - '0');
  }
  if (v > max) return false;
  *out = v;
  return true;
}

Expected<PointCloud> CloudFromColumns(std::vector<FieldColumn>& columns, std::size_t count, const std::string& name) {
  auto find = [&columns](std::initializer_list<const char*> names) -> FieldColumn* {
    for (const char* n : names)
      for (auto& c : columns)
        if (c.name == n) return &c;
    return nullptr;
  };
  FieldColumn* x = find({"x"});
  FieldColumn* y = find({"y"});
  FieldColumn* z = find({"z"});
  if (!x || !y || !z) return InvalidInput(name + ": no x, y and z fields");
  FieldColumn* packed = find({"rgb", "rgba"});
  FieldColumn* red = find({"red", "r", "diffuse_red"});
  FieldColumn* green = find({"green", "g", "diffuse_green"});
  FieldColumn* blue = find({"blue", "b", "diffuse_blue"});
  const bool separate_rgb = red && green && blue;

  PointCloud cloud;
  cloud.points.resize(count);
  for (std::size_t i = 0; i < count; ++i) cloud.points[i] = Eigen::Vector3d(x->values[i], y->values[i], z->values[i]);
  if (packed || separate_rgb) cloud.rgb.resize(count);
  auto channel = [](double v) {
    if (!(v >= 0.0)) return 0u;
    return static_cast<std::uint32_t>(std::min(v, 255.0) + 0.5);
  };
  for (std::size_t i = 0; i < count; ++i) {
    if (packed) {
      // The raw 4 bytes were stored as a uint32 value.
      cloud.rgb[i] = static_cast<std::uint32_t>(packed->values[i]) & 0x00FFFFFFu;
    } else if (separate_rgb) {
      cloud.rgb[i] = (channel(red->values[i]) << 16) | (channel(green->values[i]) << 8) | channel(blue->values[i]);
    }
  }
  std::vector<const FieldColumn*> extras;
  for (const auto& c : columns) {
    const bool used = &c == x || &c == y || &c == z || &c == packed ||
                      (separate_rgb && (&c == red || &c == green || &c == blue));
    if (!used && c.name != "_" && c.values.size() == count) extras.push_back(&c);
  }
  for (const auto* c : extras) cloud.extra_names.push_back(c->name);
  cloud.extra.resize(count * extras.size());
  for (std::size_t i = 0; i < count; ++i)
    for (std::size_t j = 0; j < extras.size(); ++j)
      cloud.extra[i * extras.size() + j] = static_cast<float>(extras[j]->values[i]);
  cloud.width = static_cast<std::uint32_t>(count);
  cloud.height = 1;
  return cloud;
}

}  // namespace sq::internal
