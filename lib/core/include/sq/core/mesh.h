// A triangle mesh, area-weighted sampling of it, and PLY export for viewing (MeshLab,
// CloudCompare).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sq/core/status.h"

namespace sq {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;  // counter-clockwise seen from outside
  // Optional per-vertex colour (same length as vertices, or empty).
  std::vector<std::array<std::uint8_t, 3>> colors;

  double Area() const;
  // Appends `other` (indices shifted), e.g. a hand ellipsoid and its frame axes in one file.
  void Append(const TriangleMesh& other);
  // Sets every vertex to one colour.
  void Paint(std::uint8_t r, std::uint8_t g, std::uint8_t b);
};

// `count` points uniform by area over the mesh. Deterministic in seed.
std::vector<Eigen::Vector3d> SampleMeshUniform(const TriangleMesh& mesh, std::size_t count, std::uint64_t seed);

// A thin box from `from` to `to` (an arrow shaft), for drawing frame axes in a mesh file.
TriangleMesh MakeSegmentMesh(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double thickness);

// Binary little-endian PLY bytes (vertex x y z as float, optional red green blue, face lists).
std::string EncodePlyMesh(const TriangleMesh& mesh);

}  // namespace sq
