// Fuzzes the robot description reader (YAML through yaml-cpp, then field validation).
#include <cstddef>
#include <cstdint>
#include <string>

#include "sq/grasp/robot.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto robot = sq::ParseRobotYaml(std::string(reinterpret_cast<const char*>(data), size), "fuzz.yaml");
  (void)robot;
  return 0;
}
