// The superquadric (superellipsoid): its inside-outside function F, F's analytic derivatives,
// the radial distance, and even sampling and meshing of its surface. Fit and grasp share this one
// module (docs/method.md section 1).
//
// In the object frame, with semi-axes a = (a1, a2, a3) > 0 and exponents e1 (z, "north-south") and
// e2 (x-y, "east-west") in (0, 2):
//
//     F(x, y, z) = ( |x/a1|^(2/e2) + |y/a2|^(2/e2) )^(e2/e1) + |z/a3|^(2/e1)
//
// F < 1 inside, F = 1 on the surface, F > 1 outside. F is homogeneous along rays from the centre:
// F(t p) = t^(2/e1) F(p), which gives the radial distance and the radial projection below.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "sq/core/geometry.h"
#include "sq/core/mesh.h"

namespace sq {

// A posed superquadric. `rotation` is world_from_object (object axes as columns), `center` the
// object origin in the world frame, so p_object = rotation^T (p_world - center).
struct Superquadric {
  Vector3d size{1.0, 1.0, 1.0};      // semi-axes a1, a2, a3 [m], > 0
  Eigen::Vector2d epsilon{1.0, 1.0};  // e1 (z exponent), e2 (x-y exponent), in (0, 2)
  Vector3d center = Vector3d::Zero();     // [m], world frame
  Matrix3d rotation = Matrix3d::Identity();  // world_from_object

  Vector3d ObjectFromWorld(const Vector3d& p_world) const {
    return rotation.transpose() * (p_world - center);
  }
  Vector3d WorldFromObject(const Vector3d& p_object) const { return rotation * p_object + center; }
  Isometry3d WorldFromObjectPose() const;
  double Volume() const;  // exact, through the Beta function (Jaklic et al.)
};

// Ok when sizes are finite and > 0, exponents finite in (0, 2), the centre finite and rotation a
// rotation matrix (within 1e-6). The message names the offending field ("size[1]: ...").
Status ValidateSuperquadric(const Superquadric& sq);

// F at a point in the object frame.
double InsideOutside(const Vector3d& size, const Eigen::Vector2d& epsilon, const Vector3d& p_object);
// F at a point in the world frame.
double InsideOutside(const Superquadric& sq, const Vector3d& p_world);

// F and its exact first derivatives at a point in the object frame.
struct InsideOutsideDerivatives {
  double value = 0.0;                          // F
  Vector3d d_point = Vector3d::Zero();         // dF/dp_object
  Vector3d d_size = Vector3d::Zero();          // dF/d(a1, a2, a3)
  Eigen::Vector2d d_epsilon = Eigen::Vector2d::Zero();  // dF/d(e1, e2)
};
InsideOutsideDerivatives InsideOutsideWithDerivatives(const Vector3d& size, const Eigen::Vector2d& epsilon,
                                                      const Vector3d& p_object);

// Euclidean approximation of the distance to the surface along the ray from the centre
// (method.md section 1): d = |p| * |1 - F(p)^(-e1/2)|, exact for points on the ray through a
// surface point. Object frame.
double RadialDistance(const Vector3d& size, const Eigen::Vector2d& epsilon, const Vector3d& p_object);

// The surface point on the ray from the centre through `direction_object` (non-zero), using the
// homogeneity of F: p = d * F(d)^(-e1/2).
Vector3d RadialSurfacePoint(const Vector3d& size, const Eigen::Vector2d& epsilon,
                            const Vector3d& direction_object);

// Outward unit normal (gradient of F normalised) at a point on or near the surface, object frame.
Vector3d SurfaceNormal(const Vector3d& size, const Eigen::Vector2d& epsilon, const Vector3d& p_object);

// A closed triangle mesh of the surface in the world frame. Vertices are the radial projections of
// an n x n grid on each face of the box [-a1, a1] x [-a2, a2] x [-a3, a3]: for box-like shapes the
// faces are sampled evenly (the classic (eta, omega) parametrisation crowds them into the edges),
// and the density stays within a small factor for round ones. 6 n^2 quads, 12 n^2 triangles.
TriangleMesh MeshSuperquadric(const Superquadric& sq, int grid_per_face = 48);

// `count` points spread uniformly by area over the whole closed surface, world frame. Points are
// drawn on the mesh by area, then projected radially onto the exact surface. Deterministic in seed.
std::vector<Vector3d> SampleSurfaceUniform(const Superquadric& sq, std::size_t count, std::uint64_t seed = 1);

}  // namespace sq
