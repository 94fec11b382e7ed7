// Helpers of the benchmark programs that are not Google Benchmark ones (fit_accuracy_bench,
// fit_generators_bench): the key=value command line (the bench's own keys with their defaults in a
// map, the FitOptions fields by a table of knobs), comma lists, percentiles.
#pragma once

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "sq/fit/fit.h"

namespace sq::bench {

namespace knob_internal {

// Reads `v`, the value of `key`, whole into *out: "" on success, else the message.
inline std::string Bad(const std::string& key, const std::string& v, const char* what) {
  return key + "=" + v + ": expected " + what;
}
inline std::string Read(const std::string& key, const std::string& v, double* out) {
  char* end = nullptr;
  errno = 0;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || errno == ERANGE) return Bad(key, v, "a number");
  *out = x;
  return "";
}
inline std::string Read(const std::string& key, const std::string& v, int* out) {
  char* end = nullptr;
  errno = 0;
  const long x = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || errno == ERANGE || x < INT_MIN || x > INT_MAX) return Bad(key, v, "an integer");
  *out = static_cast<int>(x);
  return "";
}
inline std::string Read(const std::string& key, const std::string& v, std::size_t* out) {
  char* end = nullptr;
  errno = 0;
  const unsigned long long x = std::strtoull(v.c_str(), &end, 10);
  if (v.empty() || v[0] == '-' || *end != '\0' || errno == ERANGE) return Bad(key, v, "a count");
  *out = static_cast<std::size_t>(x);
  return "";
}
inline std::string Read(const std::string& key, const std::string& v, bool* out) {
  if (v != "0" && v != "1") return Bad(key, v, "0 or 1");
  *out = v == "1";
  return "";
}
// A name: the message of sq/fit/fit.h's parser ("unknown solver 'x' (expected one of: ...)").
template <typename Enum>
std::string ReadName(const sq::Expected<Enum>& parsed, Enum* out) {
  if (!parsed.ok()) return parsed.status().message();
  *out = *parsed;
  return "";
}
inline std::string Read(const std::string&, const std::string& v, sq::FitSolver* out) {
  return ReadName(sq::ParseFitSolver(v), out);
}
inline std::string Read(const std::string&, const std::string& v, sq::FitCost* out) {
  return ReadName(sq::ParseFitCost(v), out);
}
inline std::string Read(const std::string&, const std::string& v, sq::FitLoss* out) {
  return ReadName(sq::ParseFitLoss(v), out);
}
inline std::string Read(const std::string&, const std::string& v, sq::FitHessian* out) {
  return ReadName(sq::ParseFitHessian(v), out);
}

}  // namespace knob_internal

// A FitOptions field a bench argument sets: its keys (a second one: the field's name in the other
// bench) and how a value is read into it ("" or the message of a bad value).
struct FitKnob {
  std::vector<std::string> keys;
  std::function<std::string(const std::string& key, const std::string& value, sq::FitOptions* options)> set;
};

// The knob of field `field` of the group `group` of FitOptions (options.group.field).
template <typename Group, typename T>
FitKnob Knob(std::vector<std::string> keys, Group sq::FitOptions::*group, T Group::*field) {
  return {std::move(keys), [group, field](const std::string& key, const std::string& value, sq::FitOptions* o) {
            return knob_internal::Read(key, value, &((o->*group).*field));
          }};
}

// The FitOptions fields the benches set from the command line.
inline const std::vector<FitKnob>& FitKnobs() {
  using O = sq::FitOptions;
  static const std::vector<FitKnob> knobs = {
      Knob({"solver"}, &O::solve, &O::Solve::solver),
      Knob({"cost"}, &O::solve, &O::Solve::cost),
      Knob({"hessian"}, &O::solve, &O::Solve::ipopt_hessian),
      Knob({"rounds"}, &O::solve, &O::Solve::euclidean_rounds),
      Knob({"max_iterations"}, &O::solve, &O::Solve::max_iterations),
      Knob({"tolerance"}, &O::solve, &O::Solve::tolerance),
      Knob({"clamp"}, &O::solve, &O::Solve::clamp_factor),
      Knob({"depth_bound"}, &O::solve, &O::Solve::depth_bound),
      Knob({"loss"}, &O::loss, &O::Loss::kind),
      Knob({"loss_scale"}, &O::loss, &O::Loss::scale),
      Knob({"size_penalty", "size_prior"}, &O::size_prior, &O::SizePrior::weight),
      Knob({"sparse_k", "sparse"}, &O::sparse, &O::SparseRejection::neighbours),
      Knob({"sparse_factor"}, &O::sparse, &O::SparseRejection::factor),
      Knob({"components"}, &O::sparse, &O::SparseRejection::min_component_share),
      Knob({"denoise_k", "denoise"}, &O::denoise, &O::Denoise::neighbours),
      Knob({"denoise_min", "denoise_noise"}, &O::denoise, &O::Denoise::min_noise),
      Knob({"robust"}, &O::robust, &O::Robust::enabled),
      Knob({"robust_rounds"}, &O::robust, &O::Robust::rounds),
      Knob({"robust_iterations"}, &O::robust, &O::Robust::iterations),
      Knob({"switch"}, &O::robust, &O::Robust::switch_candidates),
      Knob({"switch_points"}, &O::robust, &O::Robust::switch_points),
      Knob({"core_k"}, &O::robust, &O::Robust::core_neighbours),
      Knob({"core_factor"}, &O::robust, &O::Robust::core_factor),
      Knob({"core_min"}, &O::robust, &O::Robust::core_min_share),
      Knob({"keep_loss"}, &O::robust, &O::Robust::keep_loss),
      Knob({"restarts"}, &O::candidates, &O::Candidates::restarts),
      Knob({"candidate_points"}, &O::candidates, &O::Candidates::points),
      Knob({"candidate_iterations"}, &O::candidates, &O::Candidates::iterations),
      Knob({"candidate_tolerance"}, &O::candidates, &O::Candidates::tolerance),
      Knob({"diamond"}, &O::candidates, &O::Candidates::diamond_epsilon2),
      Knob({"start_e1"}, &O::candidates, &O::Candidates::start_epsilon1),
      Knob({"start_e2"}, &O::candidates, &O::Candidates::start_epsilon2),
      Knob({"pinched"}, &O::candidates, &O::Candidates::pinched_start),
      Knob({"touch"}, &O::support, &O::Support::touch),
      Knob({"estimate"}, &O::coverage, &O::Coverage::estimate),
      Knob({"coverage_weight"}, &O::coverage, &O::Coverage::weight),
      Knob({"coverage_samples"}, &O::coverage, &O::Coverage::samples),
      Knob({"coverage_dead_zone"}, &O::coverage, &O::Coverage::dead_zone),
      Knob({"coverage_cap"}, &O::coverage, &O::Coverage::cap),
      Knob({"max_points"}, &O::sampling, &O::Sampling::max_points),
  };
  return knobs;
}

// Reads the key=value arguments: a key of FitKnobs() sets its field of *options, one of *args (the
// bench's own keys, with their defaults) or of `own_keys` (its own keys without a default) is
// stored in *args. False, with the problem on stderr, on an argument without '=', an unknown key or
// a value its field does not take (the benches then exit 2).
inline bool ParseBenchArgs(int argc, char** argv, const std::vector<std::string>& own_keys,
                           std::map<std::string, std::string>* args, sq::FitOptions* options) {
  std::map<std::string, const FitKnob*> knobs;
  for (const FitKnob& k : FitKnobs())
    for (const std::string& key : k.keys) knobs[key] = &k;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto eq = a.find('=');
    if (eq == std::string::npos) {
      std::fprintf(stderr, "expected key=value, got %s\n", a.c_str());
      return false;
    }
    const std::string key = a.substr(0, eq), value = a.substr(eq + 1);
    const auto knob = knobs.find(key);
    if (knob != knobs.end()) {
      const std::string bad = knob->second->set(key, value, options);
      if (bad.empty()) continue;
      std::fprintf(stderr, "%s\n", bad.c_str());
      return false;
    }
    if (!args->count(key) && std::find(own_keys.begin(), own_keys.end(), key) == own_keys.end()) {
      std::string known;
      for (const auto& [k, v] : *args) known += (known.empty() ? "" : ", ") + k;
      for (const std::string& k : own_keys) known += ", " + k;
      for (const auto& [k, v] : knobs) known += ", " + k;
      std::fprintf(stderr, "unknown key '%s' (known: %s)\n", key.c_str(), known.c_str());
      return false;
    }
    (*args)[key] = value;
  }
  // A knob value its field takes can still be out of range (robust.switch_points 5): said once
  // here, not as a failed fit per view.
  if (const sq::Status s = sq::ValidateFitOptions(*options); !s.ok()) {
    std::fprintf(stderr, "%s\n", s.message().c_str());
    return false;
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
