// Private to the library: draws without replacement, shared by the fit's point subsets and the
// evaluation's per-pixel views. They use std::uniform_int_distribution, whose draws are the
// standard library's (libstdc++ on Debian); the documented figures were measured with it.
#pragma once

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <random>
#include <unordered_map>
#include <vector>

namespace sq::internal {

// The first min(count, n) entries of a uniform random permutation of [0, n) (deterministic in
// seed), in draw order: a partial Fisher-Yates shuffle of the identity that stores only the
// entries beyond `count` a swap moved, so that its work and memory are of order `count`, not n
// (50,000-point clouds).
inline std::vector<std::size_t> RandomPermutationPrefix(std::size_t n, std::size_t count, std::uint64_t seed) {
  count = std::min(count, n);
  std::vector<std::size_t> idx(count);
  std::iota(idx.begin(), idx.end(), 0);
  std::mt19937_64 rng(seed);
  std::unordered_map<std::size_t, std::size_t> moved;  // position >= count -> its entry
  moved.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    std::uniform_int_distribution<std::size_t> pick(i, n - 1);
    const std::size_t j = pick(rng);
    if (j < count) {
      std::swap(idx[i], idx[j]);
      continue;
    }
    std::swap(idx[i], moved.try_emplace(j, j).first->second);
  }
  return idx;
}

}  // namespace sq::internal
