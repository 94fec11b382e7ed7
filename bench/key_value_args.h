// The key=value command line of the benchmark programs that are not Google Benchmark ones
// (fit_accuracy_bench, fit_generators_bench): defaults in a map, each argument overriding one.
#pragma once

#include <cstdio>
#include <map>
#include <string>

namespace sq::bench {

// Sets (*args)[key] = value for each "key=value" argument; false, with a message on stderr, on an
// argument without '='.
inline bool ParseKeyValueArgs(int argc, char** argv, std::map<std::string, std::string>* args) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto eq = a.find('=');
    if (eq == std::string::npos) {
      std::fprintf(stderr, "expected key=value, got %s\n", a.c_str());
      return false;
    }
    (*args)[a.substr(0, eq)] = a.substr(eq + 1);
  }
  return true;
}

}  // namespace sq::bench
