// Fuzzes the JSON documents: the fitted-model superquadric block and the support plane.
#include <cstddef>
#include <cstdint>
#include <string>

#include "sq/io/json_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto j = sq::ParseJson(std::string(reinterpret_cast<const char*>(data), size), "fuzz");
  if (!j.ok()) return 0;
  if (j->is_object() && j->contains("superquadric")) {
    auto s = sq::SuperquadricFromJson(j->at("superquadric"), "fuzz.superquadric");
    if (s.ok() && !sq::ValidateSuperquadric(*s).ok()) __builtin_trap();  // accepted means valid
  }
  auto plane = sq::PlaneFromJson(*j, "fuzz");
  if (plane.ok() && std::abs(plane->normal.norm() - 1.0) > 1e-9) __builtin_trap();
  return 0;
}
