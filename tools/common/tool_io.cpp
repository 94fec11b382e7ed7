#include "tool_io.h"

#include "cli.h"
#include "sq/io/file_io.h"

namespace sq::cli {

Expected<PointCloud> LoadCloud(const std::string& path, const CloudReadOptions& options) {
  auto read = ReadCloud(path, options);
  if (!read.ok()) return read.status();
  const std::string name = DisplayName(path);
  if (read->non_finite_dropped > 0)
    Info(name + ": dropped " + std::to_string(read->non_finite_dropped) + " non-finite points of " +
         std::to_string(read->points_in_file));
  Detail(name + ": read " + std::to_string(read->cloud.size()) + " points (" + CloudFormatName(read->format) + ")");
  if (read->cloud.empty()) return InvalidInput(name + ": no finite points");
  return std::move(read->cloud);
}

void AddCloudFormatOption(OptionTable* table, std::string* format) {
  table->Choice("format", 0, "output format (auto: from the file name, PCD binary on stdout)",
                {"auto", "pcd", "pcd-ascii", "pcd-binary", "pcd-compressed", "ply", "ply-ascii", "ply-binary", "txt"},
                format);
}

CloudFormat OutputCloudFormat(const std::string& format, const std::string& output) {
  if (format != "auto") {
    auto parsed = ParseCloudFormat(format);
    if (parsed.ok()) return *parsed;
  }
  return output == "-" ? CloudFormat::kPcdBinary : CloudFormat::kAuto;
}

}  // namespace sq::cli
