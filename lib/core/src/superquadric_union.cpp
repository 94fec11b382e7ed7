#include "sq/core/superquadric_union.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "sq/core/mesh.h"

namespace sq {

bool InsideAnyPart(const std::vector<Superquadric>& parts, const Vector3d& p, int skip) {
  for (int k = 0; k < static_cast<int>(parts.size()); ++k)
    if (k != skip && InsideOutside(parts[k], p) < 1.0) return true;
  return false;
}

std::vector<Vector3d> SampleUnionSurface(const std::vector<Superquadric>& parts, std::size_t count,
                                         std::uint64_t seed) {
  if (parts.size() == 1) return SampleSurfaceUniform(parts[0], count, seed);
  if (parts.empty() || count == 0) return {};
  std::vector<double> area(parts.size());
  for (std::size_t k = 0; k < parts.size(); ++k) area[k] = MeshSuperquadric(parts[k], 32).Area();
  const double total = std::accumulate(area.begin(), area.end(), 0.0);
  // Draw every part's surface at one density, drop what another part covers. The exposed share is
  // not known beforehand: a first pass at `count` total samples measures it, the second draws
  // count / share so that about `count` remain.
  auto draw = [&](double per_area, std::uint64_t pass_seed) {
    std::vector<Vector3d> kept;
    for (std::size_t k = 0; k < parts.size(); ++k) {
      const auto n = static_cast<std::size_t>(std::ceil(per_area * area[k]));
      for (const Vector3d& p : SampleSurfaceUniform(parts[k], n, pass_seed + 7919 * k))
        if (!InsideAnyPart(parts, p, static_cast<int>(k))) kept.push_back(p);
    }
    return kept;
  };
  const double density = static_cast<double>(count) / total;
  std::vector<Vector3d> kept = draw(density, seed);
  const double share = static_cast<double>(kept.size()) / static_cast<double>(count);
  if (share <= 0.0) return kept;
  if (kept.size() < count) kept = draw(density / share * 1.02, seed + 1);
  std::mt19937_64 rng(seed);
  std::shuffle(kept.begin(), kept.end(), rng);
  if (kept.size() > count) kept.resize(count);
  return kept;
}

}  // namespace sq
