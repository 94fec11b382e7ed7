// A multi-superquadric model (sq-fit --parts) as one solid: the union of its parts'
// superquadrics. Reading the parts of a fitted-model document, inside tests and samples of the
// union's surface (for Chamfer scores and distances to points). World frame, metres.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sq/core/status.h"
#include "sq/core/superquadric.h"

namespace sq {

// The parts of a fitted-model document (docs/design.md): the "parts" list (each entry
// {"superquadric": {...}, ...} or a bare block) when it is present and not empty, else the single
// "superquadric" block, else the document read as a bare block. `context` prefixes messages.
Expected<std::vector<Superquadric>> ModelPartsFromJson(const nlohmann::json& doc, const std::string& context);

// True when p is strictly inside (F < 1) some part other than `skip` (-1: none skipped).
bool InsideAnyPart(const std::vector<Superquadric>& parts, const Vector3d& p_world, int skip = -1);

// About `count` points uniform by area over the surface of the union: each part's surface samples
// (SampleSurfaceUniform) that are not inside another part, drawn at one density over all parts and
// shuffled, so that any prefix is uniform too. One part: exactly SampleSurfaceUniform(part, count,
// seed). Fewer than `count` only when the union's surface is nearly empty. Deterministic in seed.
std::vector<Vector3d> SampleUnionSurface(const std::vector<Superquadric>& parts, std::size_t count,
                                         std::uint64_t seed);

// Mean distance from each point to the union's surface, approximated by the nearest of
// `surface_samples` union samples (sampling floor about 0.5 sqrt(area / surface_samples)) [m].
double MeanDistanceToUnion(const std::vector<Superquadric>& parts, const std::vector<Vector3d>& points,
                           std::size_t surface_samples = 50000, std::uint64_t seed = 5);

}  // namespace sq
