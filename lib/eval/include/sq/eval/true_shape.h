// The ground truth of a benchmark scene: either a posed superquadric or a posed triangle mesh
// (e.g. a YCB object), with the questions every score asks of it: is a point inside, samples of its
// surface, its centroid, its canonical box, and its JSON form (the "truth" block of a truth file).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sq/core/mesh.h"
#include "sq/core/status.h"
#include "sq/core/superquadric.h"
#include "sq/eval/mesh_inside.h"

namespace sq {

class TrueShape {
 public:
  enum class Kind { kSuperquadric, kMesh };

  static TrueShape FromSuperquadric(const Superquadric& sq, std::string name);
  // `mesh_object` is in its own (object) frame; world_from_object poses it. `mesh_path` is what the
  // truth file records so that the scorer can load the same mesh again.
  static TrueShape FromMesh(TriangleMesh mesh_object, const Isometry3d& world_from_object, std::string mesh_path,
                            std::string name);

  Kind kind() const { return kind_; }
  const std::string& name() const { return name_; }
  const Superquadric& superquadric() const { return superquadric_; }  // kSuperquadric only
  // The surface in the world frame (a superquadric is meshed finely).
  const TriangleMesh& surface() const { return surface_world_; }

  bool Contains(const Vector3d& p_world) const;
  // `count` points uniform by area over the whole closed surface, world frame.
  std::vector<Vector3d> SampleSurface(std::size_t count, std::uint64_t seed) const;
  // Centroid of the solid (superquadric: its centre; mesh: volume centroid, or the mean of area
  // samples when the mesh does not enclose a volume).
  Vector3d Centroid() const { return centroid_; }
  // Canonical box: half extents along the object's own axes, its centre and those axes (world).
  // Superquadric: size, center, rotation. Mesh: the bounding box in the mesh's own frame, posed.
  Vector3d box_size() const { return box_size_; }
  Vector3d box_center() const { return box_center_; }
  Matrix3d box_rotation() const { return box_rotation_; }
  // World-frame axis-aligned bounds of the surface.
  Vector3d lower() const { return lower_; }
  Vector3d upper() const { return upper_; }

  // {"kind": "superquadric", "name", "superquadric": {...}} or {"kind": "mesh", "name", "mesh": path,
  //  "world_from_object": {"position", "rotation"}}, plus the derived "centroid" and "box".
  nlohmann::json ToJson() const;

 private:
  void Finish();

  Kind kind_ = Kind::kSuperquadric;
  std::string name_;
  Superquadric superquadric_;
  std::string mesh_path_;
  Isometry3d world_from_object_ = Isometry3d::Identity();
  TriangleMesh surface_world_;
  std::shared_ptr<MeshInsideTest> inside_;  // kMesh only
  Vector3d centroid_ = Vector3d::Zero();
  Vector3d box_size_ = Vector3d::Zero(), box_center_ = Vector3d::Zero();
  Matrix3d box_rotation_ = Matrix3d::Identity();
  Vector3d lower_ = Vector3d::Zero(), upper_ = Vector3d::Zero();
};

// Reads the block written by ToJson; a mesh is loaded from its recorded path (relative paths are
// taken relative to `base_dir` when that is not empty). `context` prefixes messages.
Expected<TrueShape> TrueShapeFromJson(const nlohmann::json& j, const std::string& context,
                                      const std::string& base_dir = "");

}  // namespace sq
