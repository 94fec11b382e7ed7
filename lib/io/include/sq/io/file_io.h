// Whole-file reads and atomic writes, with "-" meaning stdin / stdout.
//
// Every output of the toolkit goes through WriteFileAtomically: the bytes are written to a
// temporary file beside the target and renamed over it only once complete, so a failure never
// leaves a truncated file for the next stage of a pipeline or a Makefile to pick up.
#pragma once

#include <cstddef>
#include <string>

#include "sq/core/status.h"

namespace sq {

// The whole content of `path` ("-" reads stdin to its end). Fails with kInvalidInput when the file
// cannot be opened or is larger than max_bytes.
Expected<std::string> ReadFileBytes(const std::string& path, std::size_t max_bytes = std::size_t(8) << 30);

// Writes `bytes` to `path` atomically (temporary file + rename), or to stdout for "-" (flushed and
// checked, so a closed pipe or a full disk is an error, not a silent loss). kIoError on failure.
Status WriteFileAtomically(const std::string& path, const std::string& bytes);

// A unique path for a scratch file in the system temporary directory; the caller removes it.
std::string MakeTemporaryPath(const std::string& suffix);

// "stdin" for "-", else the path itself: the name to put in messages.
std::string DisplayName(const std::string& path);

}  // namespace sq
