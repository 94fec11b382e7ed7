// Point-in-mesh tests for closed (or nearly closed) triangle meshes: the "inside the true shape"
// question of the fit and grasp scores when the truth is a mesh (YCB objects).
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

#include "sq/core/mesh.h"

namespace sq {

// Crossing-number test along the three coordinate axes, with a majority vote: a point is inside
// when at least two of the rays cast from it along +x, +y and +z cross the surface an odd number of
// times. One axis suffices for a watertight mesh; the vote makes small holes or a ray grazing an
// edge (scanned meshes have both) flip a verdict only when two axes go wrong at the same point.
// Triangles are binned on a grid per axis, so a query costs a few dozen triangle tests.
class MeshInsideTest {
 public:
  explicit MeshInsideTest(TriangleMesh mesh);
  bool Contains(const Eigen::Vector3d& p) const;
  // Crossings of the ray from p along +axis (0 x, 1 y, 2 z).
  int Crossings(const Eigen::Vector3d& p, int axis) const;

 private:
  struct AxisGrid {
    int u = 0, v = 0;  // the two coordinates spanning the projection plane
    Eigen::Vector2d lo, cell;
    int bins = 1;
    std::vector<std::vector<int>> triangles;  // per bin, row-major
  };
  TriangleMesh mesh_;  // a copy: the test stays valid when the caller's mesh moves
  Eigen::Vector3d lo_, hi_;
  std::array<AxisGrid, 3> grids_;
};

// Volume and centroid of the solid bounded by a closed mesh (divergence theorem over signed
// tetrahedra from the origin). For an open mesh the numbers are approximate; `volume` <= 0 means
// the orientation is inverted or the mesh is not a closed surface.
struct MeshMassProperties {
  double volume = 0.0;                              // [m^3]
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // [m]
};
MeshMassProperties ComputeMassProperties(const TriangleMesh& mesh);

}  // namespace sq
