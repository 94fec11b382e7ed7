#include "test_support.h"

#include <gtest/gtest.h>

#include <dirent.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

namespace sq::test {

std::string ToolPath(const std::string& tool) { return std::string(SQ_TOOLS_DIR) + "/" + tool; }

std::string SharedDataDir() {
  const char* env = std::getenv("SQ_SHARED_DATA");
  const std::string dir = env && *env ? env : SQ_SHARED_DATA_DIR;
  struct stat st {};
  if (::stat((dir + "/README.md").c_str(), &st) != 0) return "";
  return dir;
}

namespace {
struct ScratchRegistry {
  std::vector<std::string> dirs;
  ~ScratchRegistry() {
    for (const auto& d : dirs) std::system(("rm -rf '" + d + "'").c_str());
  }
};
ScratchRegistry& Registry() {
  static ScratchRegistry r;
  return r;
}
}  // namespace

std::string ScratchDir() {
  const char* tmp = std::getenv("TMPDIR");
  std::string tmpl = std::string(tmp && *tmp ? tmp : "/tmp") + "/sq-test-XXXXXX";
  std::vector<char> buf(tmpl.begin(), tmpl.end());
  buf.push_back('\0');
  const char* dir = ::mkdtemp(buf.data());
  std::string d = dir ? dir : "/tmp";
  Registry().dirs.push_back(d);
  return d;
}

RunResult Run(const std::string& command_line) {
  const std::string dir = ScratchDir();
  const std::string out = dir + "/stdout", err = dir + "/stderr";
  const std::string full = "( " + command_line + " ) >'" + out + "' 2>'" + err + "' </dev/null";
  const int rc = std::system(full.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(rc) ? WEXITSTATUS(rc) : 128 + (WIFSIGNALED(rc) ? WTERMSIG(rc) : 0);
  r.out = ReadText(out);
  r.err = ReadText(err);
  return r;
}

bool FileExists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::vector<std::string> Entries(const std::string& dir) {
  std::vector<std::string> names;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d))
      if (std::string(e->d_name) != "." && std::string(e->d_name) != "..") names.push_back(e->d_name);
    closedir(d);
  }
  return names;
}

Superquadric AxisAlignedBox(const Vector3d& size, const Vector3d& center, double epsilon) {
  Superquadric s;
  s.size = size;
  s.epsilon = Eigen::Vector2d(epsilon, epsilon);
  s.center = center;
  return s;
}

Superquadric UprightCylinder(double radius_m, double half_height_m, const Vector3d& center) {
  Superquadric s;
  s.size = Vector3d(radius_m, radius_m, half_height_m);
  s.epsilon = Eigen::Vector2d(0.2, 1.0);
  s.center = center;
  return s;
}

std::string IcubYamlPath() { return std::string(SQ_SOURCE_DIR) + "/robot/icub.yaml"; }

RobotDescription Icub() {
  auto robot = ReadRobotFile(IcubYamlPath());
  EXPECT_TRUE(robot.ok()) << robot.status().message();
  return *robot;
}

}  // namespace sq::test
