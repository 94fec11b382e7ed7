// Benchmark scenes with known truth: a true shape (superquadric or mesh) standing on a table in the
// robot's root frame, seen by a virtual pinhole camera through exact ray casting (so a non-convex
// mesh hides parts of itself), with Gaussian noise, uniform outliers and a seed.
//
// Default geometry is the iCub's (docs/method.md section 4, data/README.md): root frame z up, x
// backwards, y to the robot's right; the table plane z = -0.19 m; the object about 0.3 m in front
// of the robot (x = -0.3); the eyes about 0.5 m from it, above and behind.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "sq/core/cloud.h"
#include "sq/core/plane.h"
#include "sq/eval/raycast.h"
#include "sq/eval/true_shape.h"

namespace sq {

struct SceneOptions {
  // Support plane, normal up (h > 0 above). Default: the iCub table z = -0.19 m.
  Plane table{Vector3d::UnitZ(), 0.19};
  // Nominal object position on the table [m, root frame]; the object's lowest point touches the
  // table (its x-y projection is kept).
  Vector3d object_position = Vector3d(-0.30, 0.0, -0.19);
  // Uniform jitter of the object position in the table plane, +- this much on each axis [m], >= 0.
  double position_jitter_m = 0.03;
  // Random rotation of the object about the table normal (uniform in [0, 2 pi)); false keeps the
  // object's own frame aligned with the root frame.
  bool random_yaw = true;
  // Nominal camera position [m, root frame] (about the iCub's eyes) and its uniform jitter [m].
  Vector3d camera_position = Vector3d(-0.05, 0.0, 0.33);
  double camera_jitter_m = 0.02;
  // Intrinsics (the pose is set by looking at the object).
  PinholeCamera intrinsics;
  // Isotropic Gaussian noise on every surface point [m], >= 0.
  double noise_sigma_m = 0.001;
  // Outliers added, as a share of the surface points, in [0, 1); uniform in the object's bounding
  // box grown by 25 % of its largest side.
  double outlier_fraction = 0.0;
  // Keep the table's visible points within this distance of the object [m] in the cloud (0: the
  // cloud holds the object only, as after sq-filter).
  double table_radius_m = 0.0;
  // At most this many object points (a deterministic random subset of the hit pixels); 0 = all.
  std::size_t max_points = 0;
  std::uint64_t seed = 1;
};

Status ValidateSceneOptions(const SceneOptions& options);

struct Scene {
  PointCloud cloud;  // root frame
  TrueShape truth;   // posed
  Plane table;
  PinholeCamera camera;
  std::size_t object_points = 0, table_points = 0, outliers = 0;
  std::size_t visible_pixels = 0;  // object pixels before subsampling
  nlohmann::json options_json;     // the options, for the record

  // The truth file: {"frame": "root", "truth": {...}, "table": {"plane": [...]}, "camera": {...},
  // "scene": {counts and options}}.
  nlohmann::json TruthJson() const;
};

// The shape in its own frame: a superquadric (centre and rotation ignored) or a mesh.
struct ShapeSpec {
  std::string name = "object";
  std::optional<Superquadric> superquadric;
  std::optional<TriangleMesh> mesh;
  std::string mesh_path;  // recorded in the truth file
};

// Fails (kInvalidArgument) on bad options, kInvalidInput when the camera sees nothing of the object.
Expected<Scene> MakeScene(const ShapeSpec& shape, const SceneOptions& options);

// The six objects of the batch evaluation's replication of the paper's experiment (Table I). The
// paper's exact dimensions are not in our notes: these are six plausible household objects of the
// kind it grasps, as superquadrics in their own frame (z up): bottle, cereal_box, ball, mug,
// sponge, toy_car.
std::vector<ShapeSpec> PaperObjects();
// One of them by name; kInvalidArgument listing the names otherwise.
Expected<ShapeSpec> PaperObject(const std::string& name);

// A superquadric drawn from the spread the fitting benchmarks use: semi-axes 2-8 cm, exponents
// 0.1-1.5, deterministic in seed. For large batches of generated scenes.
Superquadric RandomSuperquadric(std::uint64_t seed);

// The truth file's parts, read back: the shape, the table and the camera.
struct SceneTruth {
  TrueShape truth;
  Plane table;
  std::optional<PinholeCamera> camera;
  std::string scene_name;
};
Expected<SceneTruth> ReadSceneTruth(const std::string& path);

}  // namespace sq
