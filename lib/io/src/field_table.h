// Internal: a table of typed scalar fields per point (what PCD and PLY headers describe), and its
// conversion to sq::PointCloud (x, y, z; rgb from a packed rgb/rgba field or red/green/blue;
// every other scalar field as an extra float channel).
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "sq/core/cloud.h"
#include "sq/core/status.h"

namespace sq::internal {

enum class ScalarType { kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kFloat32, kFloat64 };

inline std::size_t ScalarSize(ScalarType t) {
  switch (t) {
    case ScalarType::kInt8:
    case ScalarType::kUInt8: return 1;
    case ScalarType::kInt16:
    case ScalarType::kUInt16: return 2;
    case ScalarType::kInt32:
    case ScalarType::kUInt32:
    case ScalarType::kFloat32: return 4;
    case ScalarType::kFloat64: return 8;
  }
  return 0;
}

// Reads one little-endian scalar as double; `swap` for big-endian data.
double ReadScalar(const unsigned char* p, ScalarType t, bool swap = false);

// One point field. `values` holds count(points) doubles after parsing (only count-1 fields kept).
struct FieldColumn {
  std::string name;
  ScalarType type = ScalarType::kFloat32;
  std::vector<double> values;
  bool packed_rgb = false;  // PCD rgb/rgba: 4 raw bytes carrying 0xAARRGGBB
};

// Builds the cloud from the columns; kInvalidInput when x, y or z is missing.
Expected<PointCloud> CloudFromColumns(std::vector<FieldColumn>& columns, std::size_t count, const std::string& name);

// Reads the next whitespace-separated token of ASCII point data in [*cursor, end) (the data
// sections of ascii PCD and PLY) into `token` and advances *cursor past it. kEnd when only
// whitespace is left, kNotANumber when the token is not a number in full (strtod), kNumber with
// the value in *value otherwise.
enum class AsciiToken { kNumber, kNotANumber, kEnd };
AsciiToken NextAsciiNumber(const char** cursor, const char* end, std::string* token, double* value);

// The line of `bytes` that starts at *pos, without its '\n'; *pos moves past the '\n' (or to
// bytes.size() + 1 at the last line without one).
std::string NextLine(const std::string& bytes, std::size_t* pos);
// Splits a header line into words (spaces and tabs).
std::vector<std::string> SplitWords(const std::string& line);
// Parses a non-negative decimal integer in full; false if it is not one or exceeds `max`.
bool ParseCount(const std::string& word, std::uint64_t max, std::uint64_t* out);

}  // namespace sq::internal
