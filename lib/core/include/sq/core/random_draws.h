// Private to the library: random draws that give the same numbers with every compiler and
// standard library, for the scenes, samples and scores that golden files and the documented
// figures (docs/results.md) depend on.
//
// Two things would otherwise vary: std::uniform_real_distribution and std::normal_distribution
// leave their algorithms to the standard library, and C++ leaves the order of the draws within
// one expression (a Vector3d of three draws) open. The functions below use the raw 64-bit engine
// and draw a vector's components one statement at a time, z first, then y, then x: the order in
// which GCC evaluates a one-expression form (function arguments right to left), so that figures
// measured with GCC builds stand.
#pragma once

#include <algorithm>
#include <cmath>
#include <random>

#include "sq/core/geometry.h"

namespace sq::internal {

// Uniform in [0, 1) from the top 53 bits of one engine output.
inline double Uniform(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
}

// Standard normal by Box-Muller on two raw uniforms (the cosine branch).
inline double Gaussian(std::mt19937_64& rng) {
  const double u1 = std::max(Uniform(rng), 1e-300);
  const double u2 = Uniform(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

// Three uniforms in [0, 1), drawn z, y, x.
inline Vector3d UniformVector(std::mt19937_64& rng) {
  const double z = Uniform(rng);
  const double y = Uniform(rng);
  const double x = Uniform(rng);
  return Vector3d(x, y, z);
}

// Three standard normals, drawn z, y, x.
inline Vector3d GaussianVector(std::mt19937_64& rng) {
  const double z = Gaussian(rng);
  const double y = Gaussian(rng);
  const double x = Gaussian(rng);
  return Vector3d(x, y, z);
}

}  // namespace sq::internal
