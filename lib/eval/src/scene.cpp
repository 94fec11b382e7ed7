#include "sq/eval/scene.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "sq/core/random_draws.h"
#include "sq/io/file_io.h"
#include "sq/io/json_io.h"

namespace sq {
namespace {

// Scenes must be the same bytes everywhere: the draws of random_draws.h.
using internal::Gaussian;
using internal::GaussianVector;
using internal::Uniform;
using internal::UniformVector;

// A rotation taking +z to `normal` (the shortest one).
Matrix3d AlignZ(const Vector3d& normal) {
  return Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), normal).toRotationMatrix();
}

}  // namespace

Status ValidateSceneOptions(const SceneOptions& o) {
  if (!(o.position_jitter_m >= 0.0)) return InvalidArgument("position jitter must be >= 0");
  if (!(o.camera_jitter_m >= 0.0)) return InvalidArgument("camera jitter must be >= 0");
  if (!(o.noise_sigma_m >= 0.0)) return InvalidArgument("noise sigma must be >= 0");
  if (!(o.outlier_fraction >= 0.0 && o.outlier_fraction < 1.0)) return InvalidArgument("outlier fraction must be in [0, 1)");
  if (!(o.table_radius_m >= 0.0)) return InvalidArgument("table radius must be >= 0");
  if (o.intrinsics.width <= 0 || o.intrinsics.height <= 0 || o.intrinsics.width * o.intrinsics.height > 4096 * 4096)
    return InvalidArgument("image size must be positive and at most 4096 x 4096");
  if (!(o.intrinsics.fx > 0.0 && o.intrinsics.fy > 0.0)) return InvalidArgument("focal lengths must be > 0");
  if (std::abs(o.table.normal.norm() - 1.0) > 1e-6) return InvalidArgument("table normal must be a unit vector");
  return Status::Ok();
}

Expected<Scene> MakeScene(const ShapeSpec& shape, const SceneOptions& o) {
  SQ_RETURN_IF_ERROR(ValidateSceneOptions(o));
  if (shape.superquadric.has_value() == shape.mesh.has_value())
    return InvalidArgument("a scene needs exactly one true shape: a superquadric or a mesh");
  std::mt19937_64 rng(o.seed * 0x9E3779B97F4A7C15ULL + 12345);
  Scene scene;
  scene.table = o.table;

  // Pose: the object's z axis along the table normal, a yaw about it, lowest point on the table.
  const double yaw = o.random_yaw ? 2.0 * M_PI * Uniform(rng) : 0.0;
  const Matrix3d up = AlignZ(o.table.normal);
  const Matrix3d rotation = up * Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
  const Vector3d tangent1 = up.col(0), tangent2 = up.col(1);
  Vector3d anchor = o.object_position - o.table.SignedDistance(o.object_position) * o.table.normal;
  const double along2 = 2.0 * Uniform(rng) - 1.0;  // drawn before along1 (random_draws.h)
  const double along1 = 2.0 * Uniform(rng) - 1.0;
  anchor += o.position_jitter_m * (along1 * tangent1 + along2 * tangent2);

  TriangleMesh object_surface;
  if (shape.superquadric) {
    Superquadric sq = *shape.superquadric;
    sq.rotation = rotation;
    sq.center = Vector3d::Zero();
    // Lowest point of the rotated shape over the plane's normal: the fine mesh's vertices lie on
    // the surface, and its vertical extent is exact for shapes standing on a principal axis.
    double lowest = 1e300;
    for (const auto& v : MeshSuperquadric(sq, 32).vertices) lowest = std::min(lowest, o.table.normal.dot(v));
    sq.center = anchor - lowest * o.table.normal;
    scene.truth = TrueShape::FromSuperquadric(sq, shape.name);
  } else {
    double lowest = 1e300;
    for (const auto& v : shape.mesh->vertices) lowest = std::min(lowest, o.table.normal.dot(rotation * v));
    Isometry3d world_from_object = Isometry3d::Identity();
    world_from_object.linear() = rotation;
    world_from_object.translation() = anchor - lowest * o.table.normal;
    scene.truth = TrueShape::FromMesh(*shape.mesh, world_from_object, shape.mesh_path, shape.name);
  }
  const Vector3d target = 0.5 * (scene.truth.lower() + scene.truth.upper());

  const Vector3d jitter = 2.0 * UniformVector(rng) - Vector3d::Ones();
  scene.camera = PinholeCamera::LookAt(o.camera_position + o.camera_jitter_m * jitter, target, o.table.normal,
                                       o.intrinsics);
  const std::vector<RayHit> hits = RaycastMesh(scene.truth.surface(), scene.camera);
  const Vector3d origin = scene.camera.position();

  std::vector<std::size_t> object_pixels, table_pixels;
  for (std::size_t k = 0; k < hits.size(); ++k) {
    const int u = static_cast<int>(k % scene.camera.width), v = static_cast<int>(k / scene.camera.width);
    const Vector3d d = scene.camera.RayDirection(u, v);
    // Table: h(origin + r d) = 0.
    double table_range = std::numeric_limits<double>::infinity();
    const double along = o.table.normal.dot(d);
    if (std::abs(along) > 1e-12) {
      const double r = -o.table.SignedDistance(origin) / along;
      if (r > 0.0) table_range = r;
    }
    if (hits[k].range_m < table_range) {
      object_pixels.push_back(k);
    } else if (o.table_radius_m > 0.0 && std::isfinite(table_range)) {
      const Vector3d p = origin + table_range * d;
      if ((p - anchor).norm() <= o.table_radius_m) table_pixels.push_back(k);
    }
  }
  scene.visible_pixels = object_pixels.size();
  if (object_pixels.empty()) return InvalidInput("the camera sees nothing of the object (" + shape.name + ")");
  if (o.max_points > 0 && object_pixels.size() > o.max_points) {
    // A deterministic random subset, kept in pixel order.
    for (std::size_t i = 0; i < o.max_points; ++i) {
      const std::size_t j = i + static_cast<std::size_t>(Uniform(rng) * (object_pixels.size() - i));
      std::swap(object_pixels[i], object_pixels[std::min(j, object_pixels.size() - 1)]);
    }
    object_pixels.resize(o.max_points);
    std::sort(object_pixels.begin(), object_pixels.end());
  }

  auto noisy = [&](Vector3d p) {
    if (o.noise_sigma_m > 0.0) p += o.noise_sigma_m * GaussianVector(rng);
    return p;
  };
  Vector3d lo = Vector3d::Constant(1e300), hi = Vector3d::Constant(-1e300);
  for (std::size_t k : object_pixels) {
    const int u = static_cast<int>(k % scene.camera.width), v = static_cast<int>(k / scene.camera.width);
    Vector3d p = origin + hits[k].range_m * scene.camera.RayDirection(u, v);
    if (shape.superquadric) {
      // The ray hit a flat facet of the fine mesh: project radially onto the exact surface.
      const Superquadric& sq = scene.truth.superquadric();
      const Vector3d p_object = sq.ObjectFromWorld(p);
      if (p_object.norm() > 0.0) p = sq.WorldFromObject(RadialSurfacePoint(sq.size, sq.epsilon, p_object));
    }
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    scene.cloud.points.push_back(noisy(p));
  }
  scene.object_points = scene.cloud.points.size();
  for (std::size_t k : table_pixels) {
    const int u = static_cast<int>(k % scene.camera.width), v = static_cast<int>(k / scene.camera.width);
    const Vector3d d = scene.camera.RayDirection(u, v);
    const double r = -o.table.SignedDistance(origin) / o.table.normal.dot(d);
    scene.cloud.points.push_back(noisy(origin + r * d));
  }
  scene.table_points = table_pixels.size();
  scene.outliers = static_cast<std::size_t>(std::llround(o.outlier_fraction * scene.object_points));
  const double grow = 0.25 * (hi - lo).maxCoeff();
  lo.array() -= grow;
  hi.array() += grow;
  for (std::size_t i = 0; i < scene.outliers; ++i)
    scene.cloud.points.push_back(lo + UniformVector(rng).cwiseProduct(hi - lo));
  scene.cloud.width = static_cast<std::uint32_t>(scene.cloud.points.size());
  scene.cloud.height = 1;
  scene.cloud.frame = "root";
  // The camera centre goes into the PCD's VIEWPOINT, where sq-fit (--viewpoint, default auto)
  // finds the sensor the cloud was seen from.
  scene.cloud.sensor_origin = origin;

  scene.options_json = {{"seed", o.seed},
                        {"noise_sigma_m", o.noise_sigma_m},
                        {"outlier_fraction", o.outlier_fraction},
                        {"position_jitter_m", o.position_jitter_m},
                        {"camera_jitter_m", o.camera_jitter_m},
                        {"table_radius_m", o.table_radius_m},
                        {"max_points", o.max_points},
                        {"yaw", yaw}};
  return scene;
}

nlohmann::json Scene::TruthJson() const {
  nlohmann::json s = options_json;
  s["object_points"] = object_points;
  s["table_points"] = table_points;
  s["outliers"] = outliers;
  s["visible_pixels"] = visible_pixels;
  return {{"frame", "root"}, {"truth", truth.ToJson()}, {"table", PlaneToJson(table)}, {"camera", camera.ToJson()}, {"scene", s}};
}

std::vector<ShapeSpec> PaperObjects() {
  struct Row {
    const char* name;
    double a1, a2, a3, e1, e2;
  };
  // Semi-axes [m] and exponents.
  const Row rows[] = {{"bottle", 0.033, 0.033, 0.095, 0.1, 1.0}, {"cereal_box", 0.095, 0.03, 0.12, 0.1, 0.1},
                      {"ball", 0.035, 0.035, 0.035, 1.0, 1.0},   {"mug", 0.04, 0.04, 0.05, 0.1, 1.0},
                      {"sponge", 0.045, 0.03, 0.02, 0.3, 0.3},   {"toy_car", 0.06, 0.03, 0.025, 0.4, 0.4}};
  std::vector<ShapeSpec> out;
  for (const Row& r : rows) {
    ShapeSpec s;
    s.name = r.name;
    Superquadric sq;
    sq.size = Vector3d(r.a1, r.a2, r.a3);
    sq.epsilon = Eigen::Vector2d(r.e1, r.e2);
    s.superquadric = sq;
    out.push_back(s);
  }
  return out;
}

Expected<ShapeSpec> PaperObject(const std::string& name) {
  std::string names;
  for (const ShapeSpec& s : PaperObjects()) {
    if (s.name == name) return s;
    names += (names.empty() ? "" : ", ") + s.name;
  }
  return InvalidArgument("unknown object '" + name + "' (one of: " + names + ")");
}

Superquadric RandomSuperquadric(std::uint64_t seed) {
  std::mt19937_64 rng(seed * 0x2545F4914F6CDD1DULL + 99);
  Superquadric sq;
  for (int i = 0; i < 3; ++i) sq.size[i] = 0.02 + 0.06 * Uniform(rng);
  for (int i = 0; i < 2; ++i) sq.epsilon[i] = 0.1 + 1.4 * Uniform(rng);
  return sq;
}

Expected<SceneTruth> ReadSceneTruth(const std::string& path) {
  Expected<nlohmann::json> j = ReadJsonFile(path);
  if (!j.ok()) return j.status();
  const std::string name = DisplayName(path);
  if (!j->is_object() || !j->contains("truth")) return InvalidInput(name + ": truth: missing (not a truth file?)");
  std::string base_dir;
  const auto slash = path.find_last_of('/');
  if (slash != std::string::npos) base_dir = path.substr(0, slash);
  Expected<TrueShape> shape = TrueShapeFromJson((*j)["truth"], name + ": truth", base_dir);
  if (!shape.ok()) return shape.status();
  SceneTruth t{std::move(*shape), Plane{}, std::nullopt, ""};
  if (!j->contains("table")) return InvalidInput(name + ": table: missing");
  Expected<Plane> plane = PlaneFromJson((*j)["table"], name + ": table");
  if (!plane.ok()) return plane.status();
  t.table = *plane;
  if (j->contains("camera")) {
    Expected<PinholeCamera> camera = PinholeCameraFromJson((*j)["camera"], name + ": camera");
    if (!camera.ok()) return camera.status();
    t.camera = *camera;
  }
  t.scene_name = j->value("name", std::string());
  return t;
}

}  // namespace sq
