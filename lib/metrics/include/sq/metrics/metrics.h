// Distances between point sets and surfaces, for judging fits against the truth.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "sq/core/superquadric.h"

namespace sq {

// For each query point, the distance to its nearest neighbour in `reference` (kd-tree).
std::vector<double> NearestNeighbourDistances(const std::vector<Eigen::Vector3d>& reference,
                                              const std::vector<Eigen::Vector3d>& query);

struct ChamferDistance {
  double a_to_b_mean = 0.0;  // mean over a of the distance to the nearest point of b [m]
  double b_to_a_mean = 0.0;
  double symmetric = 0.0;    // (a_to_b_mean + b_to_a_mean) / 2 [m]
};
ChamferDistance Chamfer(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b);

// Symmetric Chamfer distance between the full closed surfaces of two superquadrics (the occluded
// side counts as much as the visible one). Each direction queries `query_samples` points of one
// surface against `reference_samples` points of the other, all uniform by area; the sampling floor
// is about 0.5 * sqrt(area / reference_samples) (0.2 mm for a 4 cm sphere with the defaults).
ChamferDistance SuperquadricChamfer(const Superquadric& a, const Superquadric& b,
                                    std::size_t query_samples = 20000, std::size_t reference_samples = 100000,
                                    std::uint64_t seed = 7);

// Mean distance from each point to the union's surface, approximated by the nearest of
// `surface_samples` union samples (sampling floor about 0.5 sqrt(area / surface_samples)) [m].
double MeanDistanceToUnion(const std::vector<Superquadric>& parts, const std::vector<Vector3d>& points,
                           std::size_t surface_samples = 50000, std::uint64_t seed = 5);

}  // namespace sq
