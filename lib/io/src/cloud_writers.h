// Internal: the PCD and PLY encoders behind cloud_io.h. Written here rather than through PCL's
// writers so that libsq does not link pcl_io, which drags in VTK (about 30 shared libraries and
// most of each tool's start-up time: a batch evaluation starts the tools thousands of times) and
// only writes through a file name. The output is what PCL writes (PCD v0.7 with a packed-float
// rgb field, LZF-compressed field-by-field binary_compressed data), so PCL tools read it.
#pragma once

#include <string>

#include "sq/core/cloud.h"
#include "sq/core/status.h"
#include "sq/io/cloud_io.h"

namespace sq::internal {

Expected<std::string> EncodePcd(const PointCloud& cloud, CloudFormat format);
std::string EncodePly(const PointCloud& cloud, bool ascii);

}  // namespace sq::internal
