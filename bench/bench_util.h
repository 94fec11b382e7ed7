// Helpers of the benchmark programs that are not Google Benchmark ones (fit_accuracy_bench,
// fit_generators_bench): the key=value command line (defaults in a map, each argument overriding
// one), comma lists, percentiles.
#pragma once

#include <algorithm>
#include <cstdio>
#include <map>
#include <sstream>
#include <string>
#include <vector>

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

// "a,b,c" -> {"a", "b", "c"}.
inline std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(item);
  return out;
}

// The q-quantile (q in [0, 1]) of v by linear interpolation between order statistics; 0 when empty.
inline double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(pos);
  const double f = pos - i;
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v.back();
}

}  // namespace sq::bench
