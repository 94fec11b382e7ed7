// Reading and writing point clouds: PCD (ascii, binary, binary_compressed) and PLY (ascii,
// binary) through PCL, and plain text lines `x y z [more columns]` (the iCub reference clouds).
// The format of an input is recognised by its content, not its name.
#pragma once

#include <cstddef>
#include <string>

#include "sq/core/cloud.h"
#include "sq/core/status.h"

namespace sq {

enum class CloudFormat {
  kAuto,                 // by content when reading; by extension (else PCD binary) when writing
  kPcdAscii,
  kPcdBinary,
  kPcdBinaryCompressed,
  kPlyAscii,
  kPlyBinary,
  kText,                 // "x y z" per line, or "x y z r g b" when the cloud has colour
};

// "pcd" (= binary), "pcd-ascii", "pcd-binary", "pcd-compressed", "ply" (= binary), "ply-ascii",
// "ply-binary", "txt"/"text"; kInvalidArgument otherwise.
Expected<CloudFormat> ParseCloudFormat(const std::string& name);
const char* CloudFormatName(CloudFormat format);
// Output format from a file name: .pcd -> PCD binary, .ply -> PLY binary, .txt/.xyz -> text,
// anything else (and "-") -> `fallback`.
CloudFormat CloudFormatForPath(const std::string& path, CloudFormat fallback = CloudFormat::kPcdBinary);

struct CloudReadOptions {
  // Keep non-finite points so that an organized cloud stays organized (stereo, depth images).
  // When false (the default for the fitting tools) they are dropped and counted.
  bool keep_non_finite = false;
  // Refuse inputs that declare (or hold) more points than this, before allocating for them (a
  // lying or hostile header, an endless stdin). 20 million points is twice the largest case
  // measured (scripts/big_cloud.sh: sq-filter and sq-fit on 10^7 points); ReadCloud also
  // refuses files larger than 128 bytes per allowed point. Both keep a tool's peak memory within a
  // few GB whatever it is given.
  std::size_t max_points = 20'000'000;
};

struct CloudReadResult {
  PointCloud cloud;
  CloudFormat format = CloudFormat::kAuto;  // what the content was recognised as
  std::size_t points_in_file = 0;           // before dropping non-finite points
  std::size_t non_finite_dropped = 0;
};

// Reads `path` ("-" = stdin). Errors are kInvalidInput and name the file, and the line or field
// where possible.
Expected<CloudReadResult> ReadCloud(const std::string& path, const CloudReadOptions& options = {});
// The same on bytes already in memory; `name` is used in messages.
Expected<CloudReadResult> ParseCloud(const std::string& bytes, const std::string& name,
                                     const CloudReadOptions& options = {});

// The encoded file content.
Expected<std::string> EncodeCloud(const PointCloud& cloud, CloudFormat format);
// Encodes and writes atomically ("-" = stdout). kAuto picks the format from the path.
Status WriteCloud(const PointCloud& cloud, const std::string& path, CloudFormat format = CloudFormat::kAuto);

}  // namespace sq
