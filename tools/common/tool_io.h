// Loading and saving for the tools, with the messages every tool prints the same way.
#pragma once

#include <string>

#include "sq/core/status.h"
#include "sq/io/cloud_io.h"

namespace sq::cli {

// Reads a cloud ("-" = stdin), prints "dropped N non-finite points" on stderr when it did, and
// fails (kInvalidInput) when nothing usable is left.
Expected<PointCloud> LoadCloud(const std::string& path, const CloudReadOptions& options = {});

}  // namespace sq::cli
