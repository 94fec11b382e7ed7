// A pinhole camera and exact ray casting of triangle meshes against it: what a depth sensor or a
// stereo rig sees of a scene, with real self-occlusion (a non-convex mesh hides parts of itself).
#pragma once

#include <vector>

#include <nlohmann/json.hpp>

#include "sq/core/geometry.h"
#include "sq/core/mesh.h"
#include "sq/core/status.h"

namespace sq {

// Optical frame: z along the viewing direction, x to the image's right, y down. Pixel (u, v) has
// its centre at column u + 0.5, row v + 0.5.
struct PinholeCamera {
  int width = 320;    // [px] (the iCub's cameras at 320 x 240)
  int height = 240;   // [px]
  double fx = 257.0;  // focal lengths [px]
  double fy = 257.0;
  double cx = 160.0;  // principal point [px]
  double cy = 120.0;
  Isometry3d world_from_camera = Isometry3d::Identity();

  // A camera at `position` looking at `target`, with image "up" as close to `up` as possible.
  static PinholeCamera LookAt(const Vector3d& position, const Vector3d& target, const Vector3d& up,
                              const PinholeCamera& intrinsics);
  Vector3d position() const { return world_from_camera.translation(); }
  // Unit ray direction through the centre of pixel (u, v), world frame.
  Vector3d RayDirection(int u, int v) const;
  // Pixel coordinates (continuous) and depth along the optical axis; false behind the camera.
  bool Project(const Vector3d& p_world, double* u, double* v, double* depth) const;
  nlohmann::json ToJson() const;
};

Expected<PinholeCamera> PinholeCameraFromJson(const nlohmann::json& j, const std::string& context);

// Nearest hit of one pixel's ray: distance along the ray [m] (infinity: no hit) and the triangle.
struct RayHit {
  double range_m = std::numeric_limits<double>::infinity();
  int triangle = -1;
};

// Casts the ray of every pixel against `mesh` (row-major, width x height hits). Each triangle is
// projected to find the pixels it may cover, and only those rays are intersected with it exactly
// (Moller-Trumbore), so the cost is about triangles + covered pixels, not their product. Triangles
// reaching behind the camera are skipped.
std::vector<RayHit> RaycastMesh(const TriangleMesh& mesh, const PinholeCamera& camera);

}  // namespace sq
