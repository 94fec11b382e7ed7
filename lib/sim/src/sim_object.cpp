// The simulated object: convex pieces of the true shape (grasp_trial.h).
#include <algorithm>
#include <cmath>
#include <cstdlib>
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

std::optional<ObjectMass> CatalogueObjectMass(const std::string& name) {
  // The six catalogue shapes are solids of household-object size (docs/sq-eval.md); their masses are
  // those of real objects of the kind, or the density of one applied to the shape's volume.
  struct Row {
    const char* name;
    double mass_kg, density_kg_m3;
    const char* source;
  };
  static const Row rows[] = {
      {"bottle", 0.0, 1000.0, "a filled drink bottle: the density of water"},
      {"cereal_box", 0.0, 163.0,
       "the YCB 003 cracker box's bulk density: 0.411 kg over 0.072 x 0.164 x 0.214 m (Calli et al., The YCB object "
       "and model set, IEEE RAM 2015)"},
      {"ball", 0.058, 0.0, "a tennis ball, 56.0-59.4 g at 6.54-6.86 cm (ITF Rules of Tennis, Appendix I)"},
      {"mug", 0.118, 0.0, "the YCB 025 mug (Calli et al., IEEE RAM 2015)"},
      {"sponge", 0.0, 54.0,
       "the YCB 026 sponge's bulk density: 6.2 g over 0.072 x 0.114 x 0.014 m (Calli et al., IEEE RAM 2015)"},
      {"toy_car", 0.0, 300.0, "a hollow plastic toy: assumed, not measured"},
  };
  for (const Row& r : rows)
    if (name == r.name) return ObjectMass{r.mass_kg, r.density_kg_m3, r.source};
  return std::nullopt;
}

std::optional<ObjectMass> UrdfObjectMass(const std::string& urdf_path) {
  std::ifstream in(urdf_path);
  if (!in) return std::nullopt;
  std::stringstream text;
  text << in.rdbuf();
  const std::string s = text.str();
  const std::size_t tag = s.find("<mass");
  if (tag == std::string::npos) return std::nullopt;
  const std::size_t value = s.find("value=", tag);
  if (value == std::string::npos || value + 7 >= s.size()) return std::nullopt;
  const double kg = std::atof(s.c_str() + value + 7);  // past value="
  if (!(kg > 0.0) || !std::isfinite(kg)) return std::nullopt;
  return ObjectMass{kg, 0.0, DisplayName(urdf_path) + " (YCB's published mass, Calli et al., IEEE RAM 2015)"};
}

namespace {
void SetMass(const std::optional<ObjectMass>& mass, SimObject* o) {
  if (!mass) return;
  o->mass_kg = mass->mass_kg;
  o->density_kg_m3 = mass->density_kg_m3;
  o->mass_source = mass->source;
}
}  // namespace

Expected<SimScene> SimSceneFromTruthFile(const std::string& truth_path, int slabs) {
  auto truth = ReadSceneTruth(truth_path);
  if (!truth.ok()) return truth.status();
  SimScene scene;
  scene.table = truth->table;
  const TrueShape& shape = truth->truth;
  if (shape.kind() == TrueShape::Kind::kSuperquadric) {
    scene.object = SimObjectFromSuperquadric(shape.superquadric(), shape.name());
    SetMass(CatalogueObjectMass(shape.name()), &scene.object);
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
  const std::string folder = mslash == std::string::npos ? std::string() : mesh_path.substr(0, mslash + 1);
  const std::string vhacd = folder + "collision_vhacd.obj";
  const std::optional<ObjectMass> mass = UrdfObjectMass(folder + "model.urdf");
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
    SetMass(mass, &scene.object);
    return scene;
  }
  // No convex decomposition beside the mesh: slabs across the canonical box's longest axis.
  Eigen::Index longest;
  shape.box_size().maxCoeff(&longest);
  scene.object = SimObjectFromMeshSlabs(shape.surface(), shape.box_rotation().col(longest), slabs, shape.name());
  SetMass(mass, &scene.object);
  return scene;
}

}  // namespace sq
