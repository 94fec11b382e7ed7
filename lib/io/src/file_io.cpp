#include "sq/io/file_io.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace sq {

std::string DisplayName(const std::string& path) { return path == "-" ? std::string("stdin") : path; }

Expected<std::string> ReadFileBytes(const std::string& path, std::size_t max_bytes) {
  std::string bytes;
  if (path == "-") {
    char buffer[1 << 16];
    std::size_t n;
    while ((n = std::fread(buffer, 1, sizeof buffer, stdin)) > 0) {
      bytes.append(buffer, n);
      if (bytes.size() > max_bytes) return InvalidInput("stdin: input larger than " + std::to_string(max_bytes) + " bytes");
    }
    if (std::ferror(stdin)) return InvalidInput(std::string("stdin: read error: ") + std::strerror(errno));
    return bytes;
  }
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return InvalidInput(path + ": cannot open: " + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) return InvalidInput(path + ": is a directory, expected a file");
  if (S_ISREG(st.st_mode) && static_cast<std::size_t>(st.st_size) > max_bytes)
    return InvalidInput(path + ": file larger than " + std::to_string(max_bytes) + " bytes");
  std::ifstream in(path, std::ios::binary);
  if (!in) return InvalidInput(path + ": cannot open: " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return InvalidInput(path + ": read error");
  return ss.str();
}

namespace {

// Writes all of `bytes` to `fd`, retrying short writes and EINTR; errno is set on failure.
bool WriteAll(int fd, const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

Status WriteFileAtomically(const std::string& path, const std::string& bytes) {
  if (path == "-" || path.empty()) {
    if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), stdout) != bytes.size())
      return IoError(std::string("stdout: write failed: ") + std::strerror(errno));
    if (std::fflush(stdout) != 0) return IoError(std::string("stdout: write failed: ") + std::strerror(errno));
    return Status::Ok();
  }
  // An existing target that is not a regular file (/dev/null, /dev/full, a FIFO, /dev/fd/N of a
  // process substitution) is written in place: renaming a temporary over it would replace the
  // device node itself (as root, `-o /dev/null` would turn /dev/null into a regular file).
  struct stat target {};
  if (::stat(path.c_str(), &target) == 0 && !S_ISREG(target.st_mode)) {
    if (S_ISDIR(target.st_mode)) return IoError(path + ": is a directory");
    const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0) return IoError(path + ": cannot open for writing: " + std::strerror(errno));
    if (!WriteAll(fd, bytes)) {
      const std::string why = std::strerror(errno);
      ::close(fd);
      return IoError(path + ": write failed: " + why);
    }
    if (::close(fd) != 0) return IoError(path + ": write failed: " + std::strerror(errno));
    return Status::Ok();
  }
  std::string tmpl = path + ".tmp.XXXXXX";
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  const int fd = ::mkstemp(name.data());
  if (fd < 0) return IoError(path + ": cannot create a file beside it: " + std::strerror(errno));
  const std::string tmp(name.data());
  if (!WriteAll(fd, bytes)) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    ::unlink(tmp.c_str());
    return IoError(path + ": write failed: " + why);
  }
  // mkstemp creates 0600; outputs are ordinary files (0666 less the umask).
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
  if (::close(fd) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    return IoError(path + ": write failed: " + why);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    return IoError(path + ": cannot rename the finished file into place: " + why);
  }
  return Status::Ok();
}

std::string MakeTemporaryPath(const std::string& suffix) {
  const char* dir = std::getenv("TMPDIR");
  std::string tmpl = std::string(dir && *dir ? dir : "/tmp") + "/sq-XXXXXX" + suffix;
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  const int fd = ::mkstemps(name.data(), static_cast<int>(suffix.size()));
  if (fd >= 0) ::close(fd);
  return std::string(name.data());
}

}  // namespace sq
