// Internal: the PCD and PLY readers behind cloud_io.h.
//
// Why by hand and not PCL's pcl::PCDReader / pcl::PLYReader: those were not written for hostile
// input. Fuzzing found a SEGV in pcl::PCDReader::read within 142 inputs (a header whose declared
// sizes disagree with its fields), and they fill a truncated binary body with whatever the file
// mapping holds. These readers validate every header field and every size against the bytes
// actually present before touching the data, and never allocate more than the declared point
// count (itself bounded by CloudReadOptions::max_points) allows. LZF decompression is liblzf's.
#pragma once

#include <string>

#include "sq/core/cloud.h"
#include "sq/core/status.h"
#include "sq/io/cloud_io.h"

namespace sq::internal {

struct ParsedCloud {
  PointCloud cloud;
  CloudFormat format = CloudFormat::kAuto;
};

Expected<ParsedCloud> ParsePcd(const std::string& bytes, const std::string& name, std::size_t max_points);
Expected<ParsedCloud> ParsePly(const std::string& bytes, const std::string& name, std::size_t max_points);

}  // namespace sq::internal
