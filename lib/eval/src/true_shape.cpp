#include "sq/eval/true_shape.h"

#include <algorithm>

#include "sq/io/json_io.h"
#include "sq/io/mesh_io.h"

namespace sq {

TrueShape TrueShape::FromSuperquadric(const Superquadric& sq, std::string name) {
  TrueShape t;
  t.kind_ = Kind::kSuperquadric;
  t.name_ = std::move(name);
  t.superquadric_ = sq;
  t.surface_world_ = MeshSuperquadric(sq, 32);
  t.centroid_ = sq.center;
  t.box_size_ = sq.size;
  t.box_center_ = sq.center;
  t.box_rotation_ = sq.rotation;
  t.Finish();
  return t;
}

TrueShape TrueShape::FromMesh(TriangleMesh mesh_object, const Isometry3d& world_from_object, std::string mesh_path,
                              std::string name) {
  TrueShape t;
  t.kind_ = Kind::kMesh;
  t.name_ = std::move(name);
  t.mesh_path_ = std::move(mesh_path);
  t.world_from_object_ = world_from_object;
  Vector3d lo = Vector3d::Constant(1e300), hi = Vector3d::Constant(-1e300);
  for (const auto& v : mesh_object.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  t.box_size_ = (hi - lo) / 2.0;
  t.box_center_ = world_from_object * ((hi + lo) / 2.0);
  t.box_rotation_ = world_from_object.linear();
  t.surface_world_ = std::move(mesh_object);
  t.surface_world_.colors.clear();
  for (auto& v : t.surface_world_.vertices) v = world_from_object * v;
  t.inside_ = std::make_shared<MeshInsideTest>(t.surface_world_);
  const MeshMassProperties mass = ComputeMassProperties(t.surface_world_);
  if (mass.volume > 0.0) {
    t.centroid_ = mass.centroid;
  } else {
    const auto samples = SampleMeshUniform(t.surface_world_, 4000, 1);
    Vector3d sum = Vector3d::Zero();
    for (const auto& p : samples) sum += p;
    t.centroid_ = samples.empty() ? t.box_center_ : Vector3d(sum / samples.size());
  }
  t.Finish();
  return t;
}

void TrueShape::Finish() {
  lower_ = Vector3d::Constant(1e300);
  upper_ = Vector3d::Constant(-1e300);
  for (const auto& v : surface_world_.vertices) {
    lower_ = lower_.cwiseMin(v);
    upper_ = upper_.cwiseMax(v);
  }
  if (kind_ == Kind::kSuperquadric) {
    // The mesh's vertices lie on the surface, but its flat triangles cut corners: grow the bounds a
    // little so that Monte Carlo boxes built on them hold the whole solid.
    const Vector3d grow = Vector3d::Constant(0.02 * superquadric_.size.maxCoeff());
    lower_ -= grow;
    upper_ += grow;
  }
}

bool TrueShape::Contains(const Vector3d& p_world) const {
  if (kind_ == Kind::kSuperquadric) return InsideOutside(superquadric_, p_world) < 1.0;
  return inside_->Contains(p_world);
}

std::vector<Vector3d> TrueShape::SampleSurface(std::size_t count, std::uint64_t seed) const {
  if (kind_ == Kind::kSuperquadric) return SampleSurfaceUniform(superquadric_, count, seed);
  return SampleMeshUniform(surface_world_, count, seed);
}

nlohmann::json TrueShape::ToJson() const {
  nlohmann::json j;
  j["name"] = name_;
  if (kind_ == Kind::kSuperquadric) {
    j["kind"] = "superquadric";
    j["superquadric"] = SuperquadricToJson(superquadric_);
  } else {
    j["kind"] = "mesh";
    j["mesh"] = mesh_path_;
    j["world_from_object"] = {{"position", ToJsonArray(Vector3d(world_from_object_.translation()))},
                              {"rotation", ToJsonArray(Matrix3d(world_from_object_.linear()))}};
  }
  j["centroid"] = ToJsonArray(centroid_);
  j["box"] = {{"size", ToJsonArray(box_size_)},
              {"center", ToJsonArray(box_center_)},
              {"rotation", ToJsonArray(box_rotation_)}};
  return j;
}

Expected<TrueShape> TrueShapeFromJson(const nlohmann::json& j, const std::string& context,
                                      const std::string& base_dir) {
  if (!j.is_object() || !j.contains("kind") || !j["kind"].is_string())
    return InvalidInput(context + ".kind: expected \"superquadric\" or \"mesh\"");
  const std::string name = j.value("name", std::string("object"));
  const std::string kind = j["kind"];
  if (kind == "superquadric") {
    if (!j.contains("superquadric")) return InvalidInput(context + ".superquadric: missing");
    Expected<Superquadric> sq = SuperquadricFromJson(j["superquadric"], context + ".superquadric");
    if (!sq.ok()) return sq.status();
    return TrueShape::FromSuperquadric(*sq, name);
  }
  if (kind != "mesh") return InvalidInput(context + ".kind: expected \"superquadric\" or \"mesh\", got \"" + kind + "\"");
  if (!j.contains("mesh") || !j["mesh"].is_string()) return InvalidInput(context + ".mesh: expected a file path");
  std::string path = j["mesh"];
  if (!base_dir.empty() && !path.empty() && path[0] != '/') path = base_dir + "/" + path;
  if (!j.contains("world_from_object")) return InvalidInput(context + ".world_from_object: missing");
  const std::string pctx = context + ".world_from_object";
  Expected<Eigen::VectorXd> position = JsonNumbers(j["world_from_object"], "position", 3, pctx);
  if (!position.ok()) return position.status();
  Expected<Matrix3d> rotation = JsonMatrix3(j["world_from_object"], "rotation", pctx);
  if (!rotation.ok()) return rotation.status();
  if (!IsRotation(*rotation, 1e-5)) return InvalidInput(pctx + ".rotation: not a rotation matrix");
  Expected<TriangleMesh> mesh = ReadMesh(path);
  if (!mesh.ok()) return mesh.status().WithContext(context + ".mesh");
  Isometry3d pose = Isometry3d::Identity();
  pose.linear() = NearestRotation(*rotation);
  pose.translation() = Vector3d(*position);
  return TrueShape::FromMesh(std::move(*mesh), pose, j["mesh"].get<std::string>(), name);
}

}  // namespace sq
