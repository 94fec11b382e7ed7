#include "sq/fit/parts_model.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "sq/core/mesh.h"
#include "sq/fit/metrics.h"
#include "sq/io/json_io.h"

namespace sq {

Expected<std::vector<Superquadric>> ModelPartsFromJson(const nlohmann::json& doc, const std::string& context) {
  std::vector<Superquadric> parts;
  if (doc.is_object() && doc.contains("parts")) {
    const nlohmann::json& list = doc["parts"];
    if (!list.is_array()) return InvalidInput(context + ": parts: expected a list of {\"superquadric\": {...}}");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string where = context + ": parts[" + std::to_string(i) + "]";
      const nlohmann::json& entry = list[i];
      const bool wrapped = entry.is_object() && entry.contains("superquadric");
      auto s = SuperquadricFromJson(wrapped ? entry["superquadric"] : entry, wrapped ? where + ": superquadric" : where);
      if (!s.ok()) return s.status();
      parts.push_back(*s);
    }
    if (!parts.empty()) return parts;
  }
  const bool wrapped = doc.is_object() && doc.contains("superquadric");
  auto s = SuperquadricFromJson(wrapped ? doc["superquadric"] : doc, wrapped ? context + ": superquadric" : context);
  if (!s.ok()) return s.status();
  parts.push_back(*s);
  return parts;
}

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

double MeanDistanceToUnion(const std::vector<Superquadric>& parts, const std::vector<Vector3d>& points,
                           std::size_t surface_samples, std::uint64_t seed) {
  if (points.empty()) return 0.0;
  const auto d = NearestNeighbourDistances(SampleUnionSurface(parts, surface_samples, seed), points);
  return std::accumulate(d.begin(), d.end(), 0.0) / static_cast<double>(d.size());
}

}  // namespace sq
