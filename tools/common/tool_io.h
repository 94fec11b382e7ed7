// Loading and saving for the tools, with the messages every tool prints the same way.
#pragma once

#include <string>

#include "cli.h"
#include "sq/core/status.h"
#include "sq/io/cloud_io.h"

namespace sq::cli {

// Reads a cloud ("-" = stdin), prints "dropped N non-finite points" on stderr when it did, and
// fails (kInvalidInput) when nothing usable is left.
Expected<PointCloud> LoadCloud(const std::string& path, const CloudReadOptions& options = {});

// The --format option of the tools that write clouds (auto, pcd, pcd-ascii, pcd-compressed, ply,
// ply-ascii, txt, ...), bound to `format` (default "auto").
void AddCloudFormatOption(OptionTable* table, std::string* format);
// The format to write `output` in: --format's choice; for "auto", PCD binary on stdout, else kAuto
// (WriteCloud then picks it from the file name).
CloudFormat OutputCloudFormat(const std::string& format, const std::string& output);

}  // namespace sq::cli
