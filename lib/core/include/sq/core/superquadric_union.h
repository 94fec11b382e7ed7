// A multi-superquadric model (sq-fit --parts) as one solid: the union of its parts'
// superquadrics. Inside tests and samples of the union's surface (for Chamfer scores, distances to
// points and comparisons). World frame, metres.
#pragma once

#include <cstdint>
#include <vector>

#include "sq/core/superquadric.h"

namespace sq {

// True when p is strictly inside (F < 1) some part other than `skip` (-1: none skipped).
bool InsideAnyPart(const std::vector<Superquadric>& parts, const Vector3d& p_world, int skip = -1);

// About `count` points uniform by area over the surface of the union: each part's surface samples
// (SampleSurfaceUniform) that are not inside another part, drawn at one density over all parts and
// shuffled, so that any prefix is uniform too. One part: exactly SampleSurfaceUniform(part, count,
// seed). Fewer than `count` only when the union's surface is nearly empty. Deterministic in seed.
std::vector<Vector3d> SampleUnionSurface(const std::vector<Superquadric>& parts, std::size_t count,
                                         std::uint64_t seed);

}  // namespace sq
