#include "sq/eval/raycast.h"

#include <algorithm>
#include <cmath>

#include "sq/io/json_io.h"

namespace sq {

PinholeCamera PinholeCamera::LookAt(const Vector3d& position, const Vector3d& target, const Vector3d& up,
                                    const PinholeCamera& intrinsics) {
  PinholeCamera c = intrinsics;
  const Vector3d z = (target - position).normalized();
  Vector3d x = z.cross(up);  // image right = forward x up (y points down)
  if (x.norm() < 1e-9) x = z.cross(Vector3d::UnitX());
  x.normalize();
  const Vector3d y = z.cross(x);
  c.world_from_camera = Isometry3d::Identity();
  c.world_from_camera.linear() << x, y, z;
  c.world_from_camera.translation() = position;
  return c;
}

Vector3d PinholeCamera::RayDirection(int u, int v) const {
  const Vector3d d_camera((u + 0.5 - cx) / fx, (v + 0.5 - cy) / fy, 1.0);
  return (world_from_camera.linear() * d_camera).normalized();
}

bool PinholeCamera::Project(const Vector3d& p_world, double* u, double* v, double* depth) const {
  const Vector3d p = world_from_camera.inverse() * p_world;
  if (p.z() <= 1e-6) return false;
  *u = fx * p.x() / p.z() + cx;
  *v = fy * p.y() / p.z() + cy;
  *depth = p.z();
  return true;
}

nlohmann::json PinholeCamera::ToJson() const {
  return {{"width", width},
          {"height", height},
          {"fx", fx},
          {"fy", fy},
          {"cx", cx},
          {"cy", cy},
          {"position", ToJsonArray(Vector3d(world_from_camera.translation()))},
          {"rotation", ToJsonArray(Matrix3d(world_from_camera.linear()))}};
}

Expected<PinholeCamera> PinholeCameraFromJson(const nlohmann::json& j, const std::string& context) {
  PinholeCamera c;
  if (!j.is_object()) return InvalidInput(context + ": expected an object");
  for (const char* key : {"width", "height"}) {
    if (!j.contains(key) || !j[key].is_number_integer() || j[key].get<int>() <= 0)
      return InvalidInput(context + "." + key + ": expected a positive integer");
  }
  c.width = j["width"];
  c.height = j["height"];
  for (auto [key, target] : {std::pair<const char*, double*>{"fx", &c.fx}, {"fy", &c.fy}, {"cx", &c.cx}, {"cy", &c.cy}}) {
    if (!j.contains(key) || !j[key].is_number()) return InvalidInput(context + "." + key + ": expected a number");
    *target = j[key];
  }
  auto position = JsonNumbers(j, "position", 3, context);
  if (!position.ok()) return position.status();
  auto rotation = JsonMatrix3(j, "rotation", context);
  if (!rotation.ok()) return rotation.status();
  c.world_from_camera.linear() = NearestRotation(*rotation);
  c.world_from_camera.translation() = Vector3d(*position);
  return c;
}

std::vector<RayHit> RaycastMesh(const TriangleMesh& mesh, const PinholeCamera& camera) {
  std::vector<RayHit> hits(std::size_t(camera.width) * camera.height);
  const Vector3d origin = camera.position();
  // Pixel ray directions are computed once.
  std::vector<Vector3d> rays(hits.size());
  for (int v = 0; v < camera.height; ++v)
    for (int u = 0; u < camera.width; ++u) rays[std::size_t(v) * camera.width + u] = camera.RayDirection(u, v);
  for (int t = 0; t < static_cast<int>(mesh.triangles.size()); ++t) {
    const auto& tri = mesh.triangles[t];
    const Vector3d& a = mesh.vertices[tri[0]];
    const Vector3d& b = mesh.vertices[tri[1]];
    const Vector3d& c = mesh.vertices[tri[2]];
    double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
    bool behind = false;
    for (const Vector3d* p : {&a, &b, &c}) {
      double u, v, depth;
      if (!camera.Project(*p, &u, &v, &depth)) {
        behind = true;
        break;
      }
      umin = std::min(umin, u);
      umax = std::max(umax, u);
      vmin = std::min(vmin, v);
      vmax = std::max(vmax, v);
    }
    if (behind) continue;
    const int u0 = std::max(0, static_cast<int>(std::floor(umin - 0.5)));
    const int u1 = std::min(camera.width - 1, static_cast<int>(std::ceil(umax - 0.5)));
    const int v0 = std::max(0, static_cast<int>(std::floor(vmin - 0.5)));
    const int v1 = std::min(camera.height - 1, static_cast<int>(std::ceil(vmax - 0.5)));
    if (u0 > u1 || v0 > v1) continue;
    const Vector3d e1 = b - a, e2 = c - a, s = origin - a;
    for (int v = v0; v <= v1; ++v) {
      for (int u = u0; u <= u1; ++u) {
        const std::size_t k = std::size_t(v) * camera.width + u;
        // Moller-Trumbore: origin + r d = a + beta e1 + gamma e2.
        const Vector3d& d = rays[k];
        const Vector3d pvec = d.cross(e2);
        const double det = e1.dot(pvec);
        if (std::abs(det) < 1e-18) continue;
        const double inv = 1.0 / det;
        const double beta = s.dot(pvec) * inv;
        if (beta < 0.0 || beta > 1.0) continue;
        const Vector3d qvec = s.cross(e1);
        const double gamma = d.dot(qvec) * inv;
        if (gamma < 0.0 || beta + gamma > 1.0) continue;
        const double range = e2.dot(qvec) * inv;
        if (range > 0.0 && range < hits[k].range_m) hits[k] = {range, t};
      }
    }
  }
  return hits;
}

}  // namespace sq
