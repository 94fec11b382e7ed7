// sq-fit on scene generators split into a tuning set and a held-out set (docs/results.md, "sq-fit
// on held-out generators"): the defaults are tuned on the tuning generators only, and the
// held-out ones report what a user's data would see. Default options, the camera not given
// unless viewpoint=1; scored by the symmetric Chamfer distance between the full closed fitted and
// true surfaces (SuperquadricChamfer, 4,000 / 20,000 samples).
//
// Scene generators (shape family x view family), each `views` scenes drawn from its own seed:
//   tuning:   random  the accuracy bench's 24 shapes in random poses, random view 0.3-0.5 m
//             table   the same shapes upright on the table z = 0, seen 60 degrees from above
//             slab    boxes and rounded boxes 9-14 mm thick, 25-70 mm wide (thicker than flat), half
//                     the views within 25 degrees of the thin axis (face-on), half random
//             plate   discs and elliptic discs half 2-3 mm thick, radii 15-50 mm, flat or rounded rims
//                     (e1 0.1 / 0.4), random poses and views (a round family thinner than flat)
//             endon   cylinders and boxes 12-25 mm across, 35-60 mm long (half sizes), seen within
//                     15 degrees of their long axis (a pose distribution the held-out set lacks)
//             tower   upright bodies (half sizes 20-70 mm across, 0.5-2.5 x that high, exponents
//                     0.1-1) off any table (no plane to give), tilted up to 10 degrees, seen 74-90
//                     degrees from above (other proportions and a narrower band than topdown)
//             squat   upright bodies wider than high (half sizes 25-70 mm across, 0.25-0.8 x that
//                     high, exponents 0.1-1) off any table, tilted up to 10 degrees, seen 58-72 degrees
//                     from above (a lower band and flatter bodies than topdown)
//             star    pinched shapes, 15-50 mm (half sizes), one exponent pinched, the other 0.2-1.9:
//                     half upright on the table seen 25-55 degrees from above with the pinched one
//                     1.2-1.8, half in random poses and views with it 1.05-1.3 or 1.8-1.9 (pose
//                     distribution or exponent range other than pinched's)
//   held-out: flat    boxes and rounded boxes 4-7.5 mm thick, 20-60 mm wide, random poses and views
//             thin    cylinders and ellipsoids 8-15 mm across, 60-120 mm long, random poses and views
//             pinched exponents 1.2-1.8 (pinched, star-like sections), random sizes, poses and views
//             grazing random shapes upright on the table seen 8-20 degrees above it
//             topdown random shapes upright on the table seen 70-88 degrees from above (the sides
//                     barely, the bottom never)
//             projected  half sizes 15-60 mm, exponents 0.2-1.6, random poses and views, the points
//                     drawn per pixel of an exact ray cast (MakeProjectedView) as a depth sensor
//                     samples: density falls with the incidence cosine, grazing walls are sparse
//             ycb     the YCB meshes grasp_bench fits (../shared/data/ycb; one line "skipped" when
//                     absent), in turn, half upright on the table seen 20-70 degrees from above, half
//                     in random poses and views, ray cast as projected. Scored by the symmetric
//                     Chamfer distance between the fitted superquadric's and the mesh's closed
//                     surfaces (ScoreFit, same sample counts): a mesh is not a superquadric, so the
//                     score has a floor; condition full with viewpoint=1 (views=16) measures the
//                     defaults' fit to the whole mesh at 0.6 mm (gelatin box) to 1.8-1.9 (cracker
//                     box), 2.8 (mustard), 5.0-5.1 (banana), 9.1-9.4 (drill), median 1.45
// The other generators draw the points uniformly by area over the camera-facing surface
// (MakePartialView); sampling=projected ray casts every generator's shapes, sampling=area draws
// projected's by area (ycb is always ray cast).
// Conditions (corruption generators):
//   tuning:   clean, noise1 / noise2 (1, 2 mm isotropic Gaussian), bbox10 (10 % outliers uniform
//             in the visible points' box grown by 25 %), shell10 (10 % outliers 3-15 mm off the
//             whole true surface, hidden side included), sphere20 (20 % outliers uniform in the
//             ball around the visible points' centroid of 1.25 x their largest distance from it)
//   held-out: noise3 (3 mm), depthnoise (Gaussian along the camera ray, sigma 2.5 mm (z / 0.4 m)^2,
//             as stereo gives), bbox20 / bbox40 (20 / 40 %), clusters10 (10 % outliers in 5 blobs
//             of 4 mm spread, uniform in the box)
//   diagnostic (not in the default list): full (the points uniform by area over the whole closed true
//             surface, no view: with viewpoint=1 the score's floor for that shape family)
// Usage: fit_generators_bench [generators=random,table,slab,plate,endon,tower,squat,star,flat,thin,pinched,grazing,topdown,projected,ycb]
//        [conditions=clean,noise2,bbox10,...] [views=24] [points=1000] [viewpoint=0|1|truedir|truesign] [plane=0|1]
//        [estimate=1|0] [depth_bound=1|0] [cost=fe1|radial|euclidean|eq2] [denoise=K] [touch=1|0] [robust=0|1]
//        [diamond=E2] [pinched=E] [sparse_factor=F] [components=S] [sparse=K] [denoise_noise=X] [restarts=1|0]
//        [candidate_points=N] [candidate_iterations=N] [candidate_tolerance=T] [size_prior=K]
//        [max_iterations=N] [tolerance=T]
//        [seed=1]
//        [verbose=0|1]
//        [sampling=own|area|projected]
// The FitOptions keys are the knobs of bench_util.h (FitKnobs), the same in fit_accuracy_bench (its
// solver, loss, hessian, robust_* ... too); an unknown key or a value its field does not take exits 2.
// plane=1 gives the table generators' fits the table (FitOptions::support.plane). viewpoint=truedir
// gives the fit the estimated camera turned to the true direction (the estimate's distance),
// viewpoint=truesign the estimated camera with its side flipped to the true one where it was on
// the wrong side (counterfactuals of the estimate; the camera is then given, and wrong_view counts
// the cameras still more than 45 degrees off).
// Prints per (generator, condition): median / p90 / max Chamfer [mm], median fit time [ms], the
// median work (FitResult::point_evaluations, thousands: a speed measure the machine's load does not
// change), and
// the share of views whose estimated (or suggested) camera direction is more than 45 degrees from
// the true one (wrong_view), with the median Chamfer of those views.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "bench_util.h"
#include "sq/core/cloud.h"
#include "sq/core/plane.h"
#include "sq/eval/accuracy_scenes.h"
#include "sq/eval/score.h"
#include "sq/eval/synthetic_view.h"
#include "sq/eval/true_shape.h"
#include "sq/fit/fit.h"
#include "sq/io/mesh_io.h"
#include "sq/metrics/metrics.h"

namespace {

using sq::bench::Percentile;
using sq::bench::Split;

using sq::Vector3d;

Eigen::Matrix3d RandomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> gauss;
  const double w = gauss(rng), x = gauss(rng), y = gauss(rng), z = gauss(rng);
  return Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
}

Vector3d RandomDirection(std::mt19937_64& rng) {
  std::normal_distribution<double> gauss;
  const double x = gauss(rng), y = gauss(rng), z = gauss(rng);
  return Vector3d(x, y, z).normalized();
}

struct Scene {
  sq::Superquadric truth;  // ycb: only its centre (the mesh's centroid) and its size (its box) are set
  Vector3d camera;
  bool on_table = false;
  std::uint64_t view_seed = 0;
  // Meshed truth, set when the view is ray cast (MakeProjectedView); a mesh for ycb.
  std::shared_ptr<const sq::TrueShape> shape;
  // Its ray-cast hits, computed on the first view and shared by every condition.
  std::shared_ptr<std::vector<Vector3d>> hits;
  // A mesh truth's surface samples for ScoreFit, drawn on the first score and shared likewise.
  std::shared_ptr<std::vector<Vector3d>> truth_samples;
};

bool IsMesh(const Scene& sc) { return sc.shape && sc.shape->kind() == sq::TrueShape::Kind::kMesh; }

struct YcbObject {
  std::string name;
  sq::TriangleMesh mesh;  // object frame
};

// The YCB meshes grasp_bench fits (FitShapes("ycb")) that are present, read once.
const std::vector<YcbObject>& YcbObjects() {
  static const std::vector<YcbObject> objects = [] {
    std::vector<YcbObject> out;
    for (const char* name : {"YcbCrackerBox", "YcbGelatinBox", "YcbMasterChefCan", "YcbMustardBottle",
                             "YcbPottedMeatCan", "YcbFoamBrick", "YcbPowerDrill", "YcbBanana"}) {
      const std::string path = std::string(SQ_SHARED_DATA_DIR) + "/ycb/" + name + "/textured_simple_reoriented.obj";
      if (!std::filesystem::exists(path)) continue;
      auto mesh = sq::ReadMesh(path);
      if (mesh.ok()) out.push_back({name, std::move(*mesh)});
    }
    return out;
  }();
  return objects;
}

// `views` scenes of the YCB objects in turn: even ones upright on the table z = 0 (turned about z)
// seen 20-70 degrees from above, odd ones in random poses and views; camera 0.3-0.5 m away.
void MakeYcbScenes(int views, std::uint64_t seed, std::vector<Scene>* out) {
  const std::vector<YcbObject>& objects = YcbObjects();
  if (objects.empty()) return;
  std::mt19937_64 rng(977 * 7919 + seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int k = 0; k < views; ++k) {
    const YcbObject& object = objects[static_cast<std::size_t>(k) % objects.size()];
    Vector3d lo = Vector3d::Constant(1e300), hi = Vector3d::Constant(-1e300);
    for (const Vector3d& v : object.mesh.vertices) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    Scene sc;
    sq::Isometry3d world_from_object = sq::Isometry3d::Identity();
    const bool upright = k % 2 == 0;
    const Eigen::Matrix3d rotation =
        upright ? Eigen::AngleAxisd(2.0 * M_PI * unit(rng), Vector3d::UnitZ()).toRotationMatrix() : RandomRotation(rng);
    world_from_object.linear() = rotation;
    const Vector3d place(0.2 * (unit(rng) - 0.5), 0.2 * (unit(rng) - 0.5), 0.2 * (unit(rng) - 0.5));
    world_from_object.translation() = place - rotation * (0.5 * (lo + hi));
    if (upright) world_from_object.translation().z() = -lo.z();  // resting on z = 0 (z up in the mesh)
    sc.shape = std::make_shared<sq::TrueShape>(
        sq::TrueShape::FromMesh(object.mesh, world_from_object, object.name, object.name));
    sc.truth.center = sc.shape->Centroid();
    sc.truth.size = sc.shape->box_size();
    sc.truth.rotation = sc.shape->box_rotation();
    const double distance = 0.3 + 0.2 * unit(rng);
    if (upright) {
      const double azimuth = 2.0 * M_PI * unit(rng), elevation = (20.0 + 50.0 * unit(rng)) * M_PI / 180.0;
      sc.camera = sc.truth.center + distance * Vector3d(std::cos(elevation) * std::cos(azimuth),
                                                        std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
      sc.on_table = true;
    } else {
      sc.camera = sc.truth.center + RandomDirection(rng) * distance;
    }
    sc.view_seed = 977 * 1000 + seed * 100 + k;
    out->push_back(std::move(sc));
  }
}

// A mesh truth's score: ScoreFit's symmetric Chamfer distance, 4,000 query against 20,000 reference
// samples each way, as SuperquadricChamfer scores the others (the IoU, not reported, at its one-sample
// minimum).
sq::FitScoreOptions MeshScoreOptions() {
  sq::FitScoreOptions o;
  o.chamfer_query_samples = 4000;
  o.chamfer_reference_samples = 20000;
  o.iou_samples = 1;
  return o;
}

// A shape of family `family` on the table z = 0 seen from `elevation` degrees (uniform in
// [lo, hi]) above it, from a random azimuth.
void PutOnTable(Scene* sc, std::mt19937_64& rng, double lo_deg, double hi_deg) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double yaw = 2.0 * M_PI * unit(rng), azimuth = 2.0 * M_PI * unit(rng);
  const double elevation = (lo_deg + (hi_deg - lo_deg) * unit(rng)) * M_PI / 180.0;
  sc->truth.rotation = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
  sc->truth.center = Vector3d(0.2 * (unit(rng) - 0.5), 0.2 * (unit(rng) - 0.5), sc->truth.size.z());
  const Vector3d dir(std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth),
                     std::sin(elevation));
  sc->camera = sc->truth.center + dir * (0.3 + 0.2 * unit(rng));
  sc->on_table = true;
}

// `views` scenes of generator `name` (false: unknown name).
bool MakeScenes(const std::string& name, int views, std::uint64_t seed, std::vector<Scene>* out) {
  if (name == "ycb") {
    MakeYcbScenes(views, seed, out);
    return true;
  }
  if (name == "random" || name == "table") {
    // Seeds 2000 + (tuning): neither the accuracy bench's tune (1) nor report (1000) draw.
    for (std::uint64_t s = 2000 + seed; static_cast<int>(out->size()) < views; ++s) {
      const auto scenes = name == "table" ? sq::AccuracyBenchTableScenes(s) : sq::AccuracyBenchScenes(s);
      for (const sq::AccuracyScene& a : scenes) {
        if (static_cast<int>(out->size()) == views) break;
        out->push_back({a.truth, a.camera, name == "table", a.view_seed});
      }
    }
    return true;
  }
  std::uint64_t family_seed = 0;
  for (char c : name) family_seed = family_seed * 131 + static_cast<unsigned char>(c);
  std::mt19937_64 rng(family_seed * 7919 + seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  for (int k = 0; k < views; ++k) {
    Scene sc;
    sq::Superquadric& t = sc.truth;
    if (name == "flat") {
      t.size = Vector3d(uniform(0.02, 0.06), uniform(0.02, 0.06), uniform(0.004, 0.0075));
      const double e = k % 2 == 0 ? 0.1 : 0.4;
      t.epsilon = Eigen::Vector2d(e, e);
    } else if (name == "thin") {
      const double r = uniform(0.004, 0.0075);
      t.size = Vector3d(r, r * uniform(0.8, 1.0), uniform(0.03, 0.06));
      t.epsilon = Eigen::Vector2d(k % 2 == 0 ? 0.1 : 1.0, 1.0);
    } else if (name == "pinched") {
      t.size = Vector3d(uniform(0.02, 0.06), uniform(0.02, 0.06), uniform(0.02, 0.06));
      t.epsilon = Eigen::Vector2d(uniform(0.2, 1.8), uniform(1.2, 1.8));
      if (k % 2 == 1) std::swap(t.epsilon[0], t.epsilon[1]);
    } else if (name == "slab") {
      t.size = Vector3d(uniform(0.025, 0.07), uniform(0.025, 0.07), uniform(0.009, 0.014));
      const double e = k % 2 == 0 ? 0.15 : 0.5;
      t.epsilon = Eigen::Vector2d(e, e);
    } else if (name == "plate") {
      const double r = uniform(0.015, 0.05);
      t.size = Vector3d(r, r * uniform(0.7, 1.0), uniform(0.002, 0.003));
      t.epsilon = Eigen::Vector2d(k % 2 == 0 ? 0.1 : 0.4, 1.0);
    } else if (name == "endon") {
      const double r = uniform(0.012, 0.025);
      t.size = Vector3d(r, k % 2 == 0 ? r : r * uniform(0.7, 1.0), uniform(0.035, 0.06));
      t.epsilon = Eigen::Vector2d(0.1, k % 2 == 0 ? 1.0 : 0.15);
    } else if (name == "tower") {
      const double w = uniform(0.02, 0.07);
      t.size = Vector3d(w, w * uniform(0.7, 1.0), w * uniform(0.5, 2.5));
      t.epsilon = Eigen::Vector2d(uniform(0.1, 1.0), uniform(0.1, 1.0));
    } else if (name == "squat") {
      const double w = uniform(0.025, 0.07);
      t.size = Vector3d(w, w * uniform(0.7, 1.0), w * uniform(0.25, 0.8));
      t.epsilon = Eigen::Vector2d(uniform(0.1, 1.0), uniform(0.1, 1.0));
    } else if (name == "star") {
      t.size = Vector3d(uniform(0.015, 0.05), uniform(0.015, 0.05), uniform(0.015, 0.05));
      // On the table: the held-out pinched range in another pose distribution; else other ranges.
      const double pinch = k % 8 < 4 ? uniform(1.2, 1.8) : k % 4 < 2 ? uniform(1.05, 1.3) : uniform(1.8, 1.9);
      t.epsilon = Eigen::Vector2d(uniform(0.2, 1.9), pinch);
      if (k % 2 == 1) std::swap(t.epsilon[0], t.epsilon[1]);
    } else if (name == "grazing" || name == "topdown") {
      t.size = Vector3d(uniform(0.02, 0.06), uniform(0.02, 0.06), uniform(0.02, 0.08));
      t.epsilon = Eigen::Vector2d(uniform(0.1, 1.0), uniform(0.1, 1.0));
    } else if (name == "projected") {
      t.size = Vector3d(uniform(0.015, 0.06), uniform(0.015, 0.06), uniform(0.015, 0.06));
      t.epsilon = Eigen::Vector2d(uniform(0.2, 1.6), uniform(0.2, 1.6));
    } else {
      return false;
    }
    if (name == "grazing" || name == "topdown") {
      PutOnTable(&sc, rng, name == "grazing" ? 8.0 : 70.0, name == "grazing" ? 20.0 : 88.0);
    } else if (name == "star" && k % 8 < 4) {
      PutOnTable(&sc, rng, 25.0, 55.0);
    } else if (name == "tower" || name == "squat") {
      if (name == "tower") PutOnTable(&sc, rng, 74.0, 90.0);
      else PutOnTable(&sc, rng, 58.0, 72.0);
      const double tilt = 10.0 * M_PI / 180.0 * unit(rng), azimuth = 2.0 * M_PI * unit(rng);
      const Vector3d axis(std::cos(azimuth), std::sin(azimuth), 0.0);
      t.rotation = Eigen::AngleAxisd(tilt, axis).toRotationMatrix() * t.rotation;
      const Vector3d offset(uniform(-0.1, 0.1), uniform(-0.1, 0.1), uniform(-0.1, 0.1));
      t.center += offset;
      sc.camera += offset;
      sc.on_table = false;
    } else if ((name == "slab" && k % 4 < 2) || name == "endon") {
      // Seen within `cone` of the object's z axis (either end), from a random azimuth.
      const double cone = (name == "slab" ? 25.0 : 15.0) * M_PI / 180.0;
      t.rotation = RandomRotation(rng);
      t.center = Vector3d(uniform(-0.1, 0.1), uniform(-0.1, 0.1), uniform(-0.1, 0.1));
      const double tilt = cone * unit(rng), azimuth = 2.0 * M_PI * unit(rng);
      const Vector3d local(std::sin(tilt) * std::cos(azimuth), std::sin(tilt) * std::sin(azimuth),
                           std::cos(tilt) * (unit(rng) < 0.5 ? -1.0 : 1.0));
      sc.camera = t.center + t.rotation * local * uniform(0.3, 0.5);
    } else {
      t.rotation = RandomRotation(rng);
      t.center = Vector3d(uniform(-0.1, 0.1), uniform(-0.1, 0.1), uniform(-0.1, 0.1));
      sc.camera = t.center + RandomDirection(rng) * uniform(0.3, 0.5);
    }
    sc.view_seed = family_seed * 1000 + seed * 100 + k;
    if (name == "projected") sc.shape = std::make_shared<sq::TrueShape>(sq::TrueShape::FromSuperquadric(t, name));
    out->push_back(sc);
  }
  return true;
}

// The view of `sc` under condition `cond` (false: unknown condition); ray casts `sc` once, on its first
// call.
bool MakeView(Scene& sc, const std::string& cond, std::size_t points, sq::PointCloud* cloud) {
  if (cond == "full") {
    cloud->points = IsMesh(sc) ? sc.shape->SampleSurface(points, sc.view_seed)
                               : sq::SampleSurfaceUniform(sc.truth, points, sc.view_seed);
    cloud->frame = "world";
    return true;
  }
  sq::PartialViewOptions view;
  view.camera_position = sc.camera;
  view.num_points = points;
  view.seed = sc.view_seed;
  if (cond == "noise1") view.noise_sigma_m = 0.001;
  else if (cond == "noise2") view.noise_sigma_m = 0.002;
  else if (cond == "noise3") view.noise_sigma_m = 0.003;
  else if (cond == "bbox10") view.outlier_fraction = 0.1;
  else if (cond == "bbox20") view.outlier_fraction = 0.2;
  else if (cond == "bbox40") view.outlier_fraction = 0.4;
  else if (cond != "clean" && cond != "depthnoise" && cond != "shell10" && cond != "clusters10" &&
           cond != "sphere20")
    return false;
  if (sc.shape && !sc.hits) {
    sq::ProjectedViewOptions projection;
    projection.target = sc.shape->Centroid();
    sc.hits = std::make_shared<std::vector<Vector3d>>(sq::ProjectedSurfaceHits(*sc.shape, sc.camera, points, projection));
  }
  sq::PartialView pv = sc.shape ? sq::MakeProjectedView(*sc.hits, view, sc.shape->Centroid())
                                : sq::MakePartialView(sc.truth, view);
  std::mt19937_64 rng(sc.view_seed * 31 + 5);
  std::normal_distribution<double> gauss;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Vector3d>& p = pv.cloud.points;
  if (cond == "depthnoise") {
    for (Vector3d& q : p) {
      const Vector3d ray = q - sc.camera;
      const double z = ray.norm();
      q += ray / z * (gauss(rng) * 0.0025 * (z / 0.4) * (z / 0.4));
    }
  }
  const std::size_t n_out = cond == "shell10" || cond == "clusters10" ? p.size() / 10 : 0;
  if (cond == "shell10") {
    const std::vector<Vector3d> surface = IsMesh(sc) ? sc.shape->SampleSurface(n_out, sc.view_seed + 3)
                                                     : sq::SampleSurfaceUniform(sc.truth, n_out, sc.view_seed + 3);
    for (std::size_t i = 0; i < n_out; ++i) {
      const Vector3d r = surface[i] - sc.truth.center;
      p[i * 10] = sc.truth.center + r * (1.0 + (0.003 + 0.012 * unit(rng)) / r.norm());
    }
  } else if (cond == "sphere20") {
    const Vector3d centroid = sq::Centroid(pv.cloud);
    double radius = 0.0;
    for (const Vector3d& q : p) radius = std::max(radius, (q - centroid).norm());
    radius *= 1.25;
    for (std::size_t i = 0; i < p.size() / 5; ++i) {
      const double x = gauss(rng), y = gauss(rng), z = gauss(rng);
      p[i * 5] = centroid + Vector3d(x, y, z).normalized() * (radius * std::cbrt(unit(rng)));
    }
  } else if (cond == "clusters10") {
    Vector3d lo = p.front(), hi = p.front();
    for (const Vector3d& q : p) {
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
    const Vector3d pad = Vector3d::Constant(0.25 * (hi - lo).maxCoeff());
    Vector3d centres[5];
    for (Vector3d& c : centres) {
      const double x = unit(rng), y = unit(rng), z = unit(rng);
      c = (lo - pad) + (Vector3d(x, y, z).array() * (hi - lo + 2 * pad).array()).matrix();
    }
    for (std::size_t i = 0; i < n_out; ++i) {
      const double x = gauss(rng), y = gauss(rng), z = gauss(rng);
      p[i * 10] = centres[i % 5] + 0.004 * Vector3d(x, y, z);
    }
  }
  *cloud = pv.cloud;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::map<std::string, std::string> args = {
      {"generators", "random,table,slab,plate,endon,tower,squat,star,flat,thin,pinched,grazing,topdown,projected,ycb"},
      {"conditions", "clean,noise1,noise2,noise3,depthnoise,bbox10,bbox20,bbox40,shell10,sphere20,clusters10"},
      {"views", "24"}, {"points", "1000"}, {"viewpoint", "0"}, {"plane", "0"}, {"seed", "1"}, {"verbose", "0"},
      {"sampling", "own"}};
  sq::FitOptions options;
  if (!sq::bench::ParseBenchArgs(argc, argv, {}, &args, &options)) return 2;
  const std::string mode = args["viewpoint"];
  const bool given = mode == "1", verbose = args["verbose"] == "1";
  const int views = std::atoi(args["views"].c_str());
  const std::size_t points = std::strtoul(args["points"].c_str(), nullptr, 10);
  const std::uint64_t seed = std::strtoull(args["seed"].c_str(), nullptr, 10);
  const std::string sampling = args["sampling"];
  if (sampling != "own" && sampling != "area" && sampling != "projected") {
    std::fprintf(stderr, "sampling: expected own, area or projected, got '%s'\n", sampling.c_str());
    return 2;
  }
  std::printf("# fit_generators_bench views=%d points=%zu viewpoint=%s plane=%s seed=%llu sampling=%s\n", views,
              points, mode.c_str(), args["plane"].c_str(), static_cast<unsigned long long>(seed), sampling.c_str());
  const sq::FitScoreOptions mesh_score = MeshScoreOptions();
  std::printf("%-8s %-10s %8s %8s %8s %8s %8s %10s %9s\n", "gen", "condition", "med_mm", "p90_mm", "max_mm",
              "med_ms", "med_kev", "wrong_view", "wrong_mm");
  for (const std::string& gen : Split(args["generators"])) {
    std::vector<Scene> scenes;
    if (!MakeScenes(gen, views, seed, &scenes)) {
      std::fprintf(stderr, "unknown generator '%s'\n", gen.c_str());
      return 2;
    }
    if (scenes.empty()) {
      std::printf("%-8s skipped: no YCB meshes in %s/ycb\n", gen.c_str(), SQ_SHARED_DATA_DIR);
      continue;
    }
    for (Scene& sc : scenes) {
      // The mesh of a YCB scene is its truth: ray cast whatever `sampling` says.
      if (sampling == "area" && !IsMesh(sc)) sc.shape.reset();
      if (sampling == "projected" && !sc.shape)
        sc.shape = std::make_shared<sq::TrueShape>(sq::TrueShape::FromSuperquadric(sc.truth, gen));
    }
    for (const std::string& cond : Split(args["conditions"])) {
      std::vector<double> chamfer, ms, work, wrong_mm;
      int wrong = 0, with_view = 0;
      for (std::size_t k = 0; k < scenes.size(); ++k) {
        Scene& sc = scenes[k];
        sq::PointCloud cloud;
        if (!MakeView(sc, cond, points, &cloud)) {
          std::fprintf(stderr, "unknown condition '%s'\n", cond.c_str());
          return 2;
        }
        sq::FitOptions o = options;
        if (given) o.coverage.viewpoint = sc.camera;
        if (args["plane"] == "1" && sc.on_table) o.support.plane = sq::Plane{};
        if (mode == "truedir" || mode == "truesign") {
          // Counterfactuals of the estimate: its camera with the true direction (same distance from
          // the points' centroid), or with its side flipped to the true one; given to the fit.
          const auto estimated = sq::FitSuperquadric(cloud, o);
          if (estimated.ok() && estimated->viewpoint.has_value()) {
            const Vector3d centroid = sq::Centroid(cloud);
            const Vector3d offset = *estimated->viewpoint - centroid, truth = sc.camera - centroid;
            if (mode == "truedir") o.coverage.viewpoint = centroid + truth.normalized() * offset.norm();
            else o.coverage.viewpoint = centroid + (offset.dot(truth) < 0.0 ? -offset : offset);
          }
        }
        const auto fit = sq::FitSuperquadric(cloud, o);
        if (!fit.ok()) {
          chamfer.push_back(1e3);
          if (verbose) std::printf("  %s %zu: %s\n", gen.c_str(), k, fit.status().message().c_str());
          continue;
        }
        if (IsMesh(sc) && !sc.truth_samples)
          sc.truth_samples = std::make_shared<std::vector<Vector3d>>(
              sc.shape->SampleSurface(mesh_score.chamfer_reference_samples, mesh_score.seed));
        const double c =
            1e3 * (IsMesh(sc) ? sq::ScoreFit(*sc.shape, fit->superquadric, mesh_score, sc.truth_samples.get()).chamfer_m
                              : sq::SuperquadricChamfer(fit->superquadric, sc.truth, 4000, 20000).symmetric);
        chamfer.push_back(c);
        ms.push_back(fit->time_ms);
        work.push_back(1e-3 * static_cast<double>(fit->point_evaluations));
        bool is_wrong = false;
        double view_cosine = 1.0;
        if (fit->viewpoint.has_value()) {
          const Vector3d centroid = sq::Centroid(cloud);
          const double cosine = (*fit->viewpoint - centroid).normalized().dot((sc.camera - centroid).normalized());
          ++with_view;
          view_cosine = cosine;
          if (cosine < std::cos(M_PI / 4.0)) {
            ++wrong;
            is_wrong = true;
            wrong_mm.push_back(c);
          }
        }
        if (verbose) {
          const sq::Superquadric& m = fit->superquadric;
          // A mesh truth has no exponents: its name and the half extents of its box.
          char truth[160];
          if (IsMesh(sc))
            std::snprintf(truth, sizeof truth, "%s box %.1f %.1f %.1f", sc.shape->name().c_str(),
                          1e3 * sc.truth.size.x(), 1e3 * sc.truth.size.y(), 1e3 * sc.truth.size.z());
          else
            std::snprintf(truth, sizeof truth, "%.1f %.1f %.1f e %.2f %.2f", 1e3 * sc.truth.size.x(),
                          1e3 * sc.truth.size.y(), 1e3 * sc.truth.size.z(), sc.truth.epsilon[0], sc.truth.epsilon[1]);
          std::printf("  %s %zu %s: %.2f mm  truth %s  fit %.1f %.1f %.1f e %.2f %.2f %s%s cos %.2f\n", gen.c_str(), k,
                      cond.c_str(), c, truth, 1e3 * m.size.x(), 1e3 * m.size.y(), 1e3 * m.size.z(), m.epsilon[0],
                      m.epsilon[1], fit->viewpoint_source.c_str(), is_wrong ? " WRONG-VIEW" : "", view_cosine);
        }
      }
      std::printf("%-8s %-10s %8.2f %8.2f %8.2f %8.2f %8.0f %9.0f%% %9.2f\n", gen.c_str(), cond.c_str(),
                  Percentile(chamfer, 0.5), Percentile(chamfer, 0.9),
                  *std::max_element(chamfer.begin(), chamfer.end()), Percentile(ms, 0.5), Percentile(work, 0.5),
                  with_view > 0 ? 100.0 * wrong / with_view : 0.0, Percentile(wrong_mm, 0.5));
      std::fflush(stdout);
    }
  }
  return 0;
}
