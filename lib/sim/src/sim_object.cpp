// The simulated object: convex pieces of the true shape (grasp_trial.h).
#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "sq/eval/scene.h"
#include "sq/io/file_io.h"
#include "sq/io/json_io.h"
#include "sq/io/mesh_io.h"
#include "sq/sim/grasp_trial.h"

namespace sq {

SimObject SimObjectFromSuperquadric(const Superquadric& sq, const std::string& name, int grid_per_face) {
  SimObject o;
  o.name = name;
  // Exponents in (0, 2) (ValidateSuperquadric) make every superquadric convex: one piece.
  o.pieces.push_back(MeshSuperquadric(sq, grid_per_face));
  o.decomposition = "superquadric";
  return o;
}

SimObject SimObjectFromMeshSlabs(const TriangleMesh& mesh, const Vector3d& axis_world, int slabs, const std::string& name) {
  SimObject o;
  o.name = name;
  o.decomposition = "slabs";
  const Vector3d u = axis_world.normalized();
  double lo = 1e300, hi = -1e300;
  for (const auto& v : mesh.vertices) {
    lo = std::min(lo, u.dot(v));
    hi = std::max(hi, u.dot(v));
  }
  slabs = std::max(1, slabs);
  const double step = (hi - lo) / slabs;
  for (int k = 0; k < slabs; ++k) {
    const double a = lo + k * step, b = (k + 1 == slabs) ? hi : lo + (k + 1) * step;
    TriangleMesh piece;
    for (const auto& v : mesh.vertices)
      if (u.dot(v) >= a - 1e-12 && u.dot(v) <= b + 1e-12) piece.vertices.push_back(v);
    // Where an edge crosses a slab face, the crossing point belongs to both slabs.
    for (const auto& t : mesh.triangles)
      for (int e = 0; e < 3; ++e) {
        const Vector3d& p = mesh.vertices[t[e]];
        const Vector3d& q = mesh.vertices[t[(e + 1) % 3]];
        const double sp = u.dot(p), sq = u.dot(q);
        for (double cut : {a, b})
          if ((sp - cut) * (sq - cut) < 0.0) piece.vertices.push_back(p + (q - p) * ((cut - sp) / (sq - sp)));
      }
    if (piece.vertices.size() >= 4) o.pieces.push_back(std::move(piece));
  }
  return o;
}

Expected<std::vector<TriangleMesh>> ReadObjGroups(const std::string& path) {
  auto bytes = ReadFileBytes(path);
  if (!bytes.ok()) return bytes.status();
  std::vector<Vector3d> all;
  std::vector<std::vector<int>> groups(1);
  std::istringstream in(*bytes);
  std::size_t line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") {
      double x, y, z;
      if (!(ls >> x >> y >> z) || !std::isfinite(x + y + z))
        return InvalidInput(DisplayName(path) + ":" + std::to_string(line_no) + ": bad vertex");
      all.emplace_back(x, y, z);
    } else if ((tag == "o" || tag == "g") && !groups.back().empty()) {
      groups.emplace_back();
    } else if (tag == "f") {
      for (std::string w; ls >> w;) {
        const int i = std::atoi(w.c_str());
        const int idx = i < 0 ? static_cast<int>(all.size()) + i : i - 1;
        if (idx < 0 || idx >= static_cast<int>(all.size()))
          return InvalidInput(DisplayName(path) + ":" + std::to_string(line_no) + ": face index out of range");
        groups.back().push_back(idx);
      }
    }
  }
  std::vector<TriangleMesh> out;
  for (auto& g : groups) {
    std::sort(g.begin(), g.end());
    g.erase(std::unique(g.begin(), g.end()), g.end());
    if (g.size() < 4) continue;
    TriangleMesh m;
    for (int i : g) m.vertices.push_back(all[i]);
    out.push_back(std::move(m));
  }
  if (out.empty()) return InvalidInput(DisplayName(path) + ": no object with 4 or more vertices");
  return out;
}

Expected<SimScene> SimSceneFromTruthFile(const std::string& truth_path, int slabs) {
  auto truth = ReadSceneTruth(truth_path);
  if (!truth.ok()) return truth.status();
  SimScene scene;
  scene.table = truth->table;
  const TrueShape& shape = truth->truth;
  if (shape.kind() == TrueShape::Kind::kSuperquadric) {
    scene.object = SimObjectFromSuperquadric(shape.superquadric(), shape.name());
    return scene;
  }
  // A mesh: its recorded path (relative to the truth file's folder), then collision_vhacd.obj beside it.
  auto doc = ReadJsonFile(truth_path);
  if (!doc.ok()) return doc.status();
  const nlohmann::json& t = (*doc)["truth"];
  std::string mesh_path = t.value("mesh", std::string());
  const auto slash = truth_path.find_last_of('/');
  if (!mesh_path.empty() && mesh_path[0] != '/' && slash != std::string::npos)
    mesh_path = truth_path.substr(0, slash) + "/" + mesh_path;
  const auto mslash = mesh_path.find_last_of('/');
  const std::string vhacd = (mslash == std::string::npos ? std::string() : mesh_path.substr(0, mslash + 1)) +
                            "collision_vhacd.obj";
  if (std::ifstream(vhacd).good()) {
    auto pieces = ReadObjGroups(vhacd);
    if (!pieces.ok()) return pieces.status();
    auto position = JsonNumbers(t["world_from_object"], "position", 3, DisplayName(truth_path) + ": truth.world_from_object");
    if (!position.ok()) return position.status();
    auto rotation = JsonMatrix3(t["world_from_object"], "rotation", DisplayName(truth_path) + ": truth.world_from_object");
    if (!rotation.ok()) return rotation.status();
    const Matrix3d r = NearestRotation(*rotation);
    for (auto& p : *pieces)
      for (auto& v : p.vertices) v = r * v + Vector3d(*position);
    scene.object.name = shape.name();
    scene.object.pieces = std::move(*pieces);
    scene.object.decomposition = "vhacd";
    return scene;
  }
  // No convex decomposition beside the mesh: slabs across the canonical box's longest axis.
  Eigen::Index longest;
  shape.box_size().maxCoeff(&longest);
  scene.object = SimObjectFromMeshSlabs(shape.surface(), shape.box_rotation().col(longest), slabs, shape.name());
  return scene;
}

}  // namespace sq
