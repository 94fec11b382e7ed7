// Shared helpers for the tests: paths, running the built tools, scratch directories, shapes.
#pragma once

#include <string>
#include <vector>

#include "sq/core/superquadric.h"
#include "sq/grasp/robot.h"

namespace sq::test {

// Absolute path of a built tool ("sq-fit").
std::string ToolPath(const std::string& tool);
// The shared reference data folder (../shared/data from the source tree), or "" when absent.
std::string SharedDataDir();
// A fresh empty directory under the system temporary directory, removed at exit.
std::string ScratchDir();

struct RunResult {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};
// Runs a shell command line (through /bin/sh), capturing stdout and stderr.
RunResult Run(const std::string& command_line);

bool FileExists(const std::string& path);
// The names in a directory, without "." and ".." (empty when it cannot be read).
std::vector<std::string> Entries(const std::string& dir);
std::string ReadText(const std::string& path);
void WriteText(const std::string& path, const std::string& text);

// An axis-aligned box-like superquadric: semi-axes `size`, centre `center`, both exponents
// `epsilon` (squarer below 1).
Superquadric AxisAlignedBox(const Vector3d& size, const Vector3d& center, double epsilon = 0.1);
// An upright cylinder-like superquadric (exponents 0.2, 1.0: flat ends, round section, axis along
// world z): section radius and half-height [m], centre `center`.
Superquadric UprightCylinder(double radius_m, double half_height_m, const Vector3d& center);

// The path of the source tree's iCub description, robot/icub.yaml.
std::string IcubYamlPath();
// The iCub description of the source tree (robot/icub.yaml); a failed load is a test failure.
RobotDescription Icub();

}  // namespace sq::test

// Skips the current test with a message when ../shared/data is absent.
#define SQ_REQUIRE_SHARED_DATA()                                                   \
  do {                                                                             \
    if (::sq::test::SharedDataDir().empty())                                       \
      GTEST_SKIP() << "../shared/data is absent: skipping the real-data test";     \
  } while (0)
