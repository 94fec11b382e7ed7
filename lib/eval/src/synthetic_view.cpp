#include "sq/eval/synthetic_view.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <utility>

#include "sq/core/random_subset.h"

namespace sq {

namespace {

std::size_t OutlierCount(const PartialViewOptions& o) {
  const std::size_t n = std::max<std::size_t>(o.num_points, 1);
  return std::min(n - 1, static_cast<std::size_t>(o.outlier_fraction * n + 0.5));
}

// Noise on the surface points `visible`, `outliers` uniform outliers in their grown box (around
// `fallback_center` when there are none), shuffled together.
PartialView Corrupt(std::vector<Vector3d> visible, const PartialViewOptions& o, std::size_t outliers,
                    const Vector3d& fallback_center);

}  // namespace

PartialView MakePartialView(const Superquadric& truth, const PartialViewOptions& o) {
  const std::size_t n = std::max<std::size_t>(o.num_points, 1);
  const std::size_t outliers = OutlierCount(o);
  const std::size_t inliers = n - outliers;

  // Draw surface samples in batches until enough face the camera (about half of them do).
  std::vector<Vector3d> visible;
  std::uint64_t batch_seed = o.seed * 7919 + 1;
  while (visible.size() < inliers) {
    const std::size_t want = 2 * (inliers - visible.size()) + 64;
    for (const Vector3d& p : SampleSurfaceUniform(truth, want, batch_seed++)) {
      const Vector3d normal = truth.rotation * SurfaceNormal(truth.size, truth.epsilon, truth.ObjectFromWorld(p));
      if (normal.dot(o.camera_position - p) > 0.0) visible.push_back(p);
      if (visible.size() == inliers) break;
    }
    if (batch_seed > o.seed * 7919 + 1000) break;  // camera inside the object: nothing is visible
  }
  return Corrupt(std::move(visible), o, outliers, truth.center);
}

namespace {

PartialView Corrupt(std::vector<Vector3d> visible, const PartialViewOptions& o, std::size_t outliers,
                    const Vector3d& fallback_center) {
  PartialView view;
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  // Every draw is its own statement, in the order GCC evaluated the original one-expression form
  // (arguments right to left: z first), so the views are the same with every compiler and the
  // figures measured on them stand (C++ leaves the order of draws within one expression open).
  for (Vector3d& p : visible) {
    if (o.noise_sigma_m > 0.0) {
      const double nz = gauss(rng), ny = gauss(rng), nx = gauss(rng);
      p += o.noise_sigma_m * Vector3d(nx, ny, nz);
    }
  }

  Vector3d lo = Vector3d::Constant(1e300), hi = Vector3d::Constant(-1e300);
  for (const Vector3d& p : visible) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (visible.empty()) lo = hi = fallback_center;
  const double grow = o.outlier_margin * (hi - lo).maxCoeff();
  lo.array() -= grow;
  hi.array() += grow;
  std::uniform_real_distribution<double> unit(0.0, 1.0);

  view.cloud.points = std::move(visible);
  view.is_outlier.assign(view.cloud.points.size(), false);
  for (std::size_t k = 0; k < outliers; ++k) {
    const double uz = unit(rng), uy = unit(rng), ux = unit(rng);
    view.cloud.points.push_back(lo + Vector3d(ux, uy, uz).cwiseProduct(hi - lo));
    view.is_outlier.push_back(true);
  }
  // Interleave outliers with inliers so that a stride subsample keeps the mixture.
  std::vector<std::size_t> order(view.cloud.points.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  PartialView shuffled;
  shuffled.cloud = view.cloud.Select(order);
  shuffled.is_outlier.reserve(order.size());
  for (std::size_t i : order) shuffled.is_outlier.push_back(view.is_outlier[i]);
  shuffled.cloud.frame = "world";
  return shuffled;
}

// The exact crossing of the ray origin + t d (t near `range`) with the superquadric's surface, the
// first one before `range` when the mesh hit is inside, else the first one after it; false when
// there is none within 5 mm.
bool RefineOnSuperquadric(const Superquadric& truth, const Vector3d& origin, const Vector3d& d, double range,
                          double* refined) {
  const double step = 2.5e-4, reach = 5e-3;
  auto outside = [&](double t) { return InsideOutside(truth, origin + t * d) > 1.0; };
  double t_out = range, t_in = range;
  if (outside(range)) {
    for (t_in = range + step; t_in <= range + reach && outside(t_in); t_in += step) {}
    if (t_in > range + reach) return false;
    t_out = t_in - step;
  } else {
    for (t_out = range - step; t_out >= range - reach && !outside(t_out); t_out -= step) {}
    if (t_out < range - reach) return false;
    t_in = t_out + step;
  }
  for (int i = 0; i < 60 && t_in - t_out > 1e-10; ++i) {
    const double mid = 0.5 * (t_out + t_in);
    (outside(mid) ? t_out : t_in) = mid;
  }
  *refined = 0.5 * (t_out + t_in);
  return true;
}

std::uint64_t Mix(std::uint64_t x) {  // the splitmix64 finaliser
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Whether every edge of `mesh` (its ends told apart by exact position, so that a seam's copies of
// a vertex are one) lies in an even number of triangles: then the mesh bounds a solid (mod 2), and
// the camera's ray through a pixel it covers crosses it at least twice. Tested in one pass by the
// XOR of the edges' hashes (a wrong "closed" with probability about 2^-64).
bool IsClosed(const TriangleMesh& mesh) {
  std::vector<std::uint64_t> vertex(mesh.vertices.size());
  for (std::size_t i = 0; i < vertex.size(); ++i) {
    std::uint64_t h = 0;
    for (int k = 0; k < 3; ++k) {
      std::uint64_t bits;
      std::memcpy(&bits, &mesh.vertices[i][k], sizeof bits);
      h = Mix(h ^ bits);
    }
    vertex[i] = h;
  }
  std::uint64_t parity = 0;
  bool any = false;
  for (const auto& t : mesh.triangles) {
    for (int e = 0; e < 3; ++e) {
      const std::uint64_t a = vertex[t[e]], b = vertex[t[(e + 1) % 3]];
      if (a == b) continue;
      parity ^= Mix(std::min(a, b) * 0x9e3779b97f4a7c15ULL + std::max(a, b));
      any = true;
    }
  }
  return any && parity == 0;
}

// An upper bound on the silhouette's area in `camera`'s pixels, the mesh in front of the camera:
// the summed projected areas of the triangles, halved for a closed mesh (each pixel it covers,
// it covers at least twice; exactly twice where it is convex).
double SilhouetteAreaBoundPx(const TriangleMesh& mesh, const PinholeCamera& camera) {
  std::vector<Eigen::Vector2d> uv(mesh.vertices.size());
  for (std::size_t i = 0; i < uv.size(); ++i) {
    double depth = 0.0;
    camera.Project(mesh.vertices[i], &uv[i].x(), &uv[i].y(), &depth);
  }
  double twice = 0.0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector2d ab = uv[t[1]] - uv[t[0]], ac = uv[t[2]] - uv[t[0]];
    twice += std::abs(ab.x() * ac.y() - ab.y() * ac.x());
  }
  return (IsClosed(mesh) ? 0.25 : 0.5) * twice;
}

// Pixels whose centre falls in a silhouette outnumber its area by less than this factor (the rim;
// at most 1.009 measured over fit_generators_bench's 360 scenes, sampling=projected), so that the
// first resolution tried is not above the lowest sufficient one.
constexpr double kAreaMargin = 1.03;

}  // namespace

std::vector<Vector3d> ProjectedSurfaceHits(const TrueShape& truth, const Vector3d& camera_position,
                                           std::size_t min_hits, const ProjectedViewOptions& p,
                                           PinholeCamera* camera_out) {
  const TriangleMesh& mesh = truth.surface();
  double bound = 0.0;
  for (const Vector3d& v : mesh.vertices) bound = std::max(bound, (v - p.target).norm());
  const double distance = (camera_position - p.target).norm();
  std::vector<Vector3d> hits;
  if (bound <= 0.0 || distance <= bound) return hits;  // no surface, or the camera is inside its bound
  // Half the angle the bounding sphere subtends; its tangent at unit depth is the image half-width.
  const double half_width = std::tan(std::asin(bound / distance));
  auto camera_at = [&](int doubling) {
    const int radius = std::max(1, p.radius_px) << doubling;
    PinholeCamera intrinsics;
    intrinsics.width = intrinsics.height = 2 * radius + 2;
    intrinsics.fx = intrinsics.fy = radius / half_width;
    intrinsics.cx = intrinsics.cy = radius + 1.0;
    return PinholeCamera::LookAt(camera_position, p.target, p.up, intrinsics);
  };
  const double wanted = p.min_hits_per_point * static_cast<double>(min_hits);
  // The first resolution tried: the lowest at which the silhouette's area bound could give the
  // hits wanted; one cast unless the silhouette covers fewer pixels than its bound says.
  int doubling = 0;
  const double area = SilhouetteAreaBoundPx(mesh, camera_at(0));
  while (doubling < p.max_doublings && kAreaMargin * area * std::pow(4.0, doubling) < wanted) ++doubling;
  for (; doubling <= p.max_doublings; ++doubling) {
    const PinholeCamera camera = camera_at(doubling);
    const std::vector<RayHit> rays = RaycastMesh(mesh, camera);
    hits.clear();
    for (int v = 0; v < camera.height; ++v) {
      for (int u = 0; u < camera.width; ++u) {
        const RayHit& h = rays[std::size_t(v) * camera.width + u];
        if (h.triangle < 0) continue;
        const Vector3d d = camera.RayDirection(u, v);
        double range = h.range_m;
        if (truth.kind() == TrueShape::Kind::kSuperquadric &&
            !RefineOnSuperquadric(truth.superquadric(), camera_position, d, h.range_m, &range))
          continue;
        hits.push_back(camera_position + range * d);
      }
    }
    if (camera_out != nullptr) *camera_out = camera;
    if (static_cast<double>(hits.size()) >= wanted) break;
  }
  return hits;
}

PartialView MakeProjectedView(const TrueShape& truth, const PartialViewOptions& o, const ProjectedViewOptions& p) {
  const std::size_t n = std::max<std::size_t>(o.num_points, 1);
  return MakeProjectedView(ProjectedSurfaceHits(truth, o.camera_position, n - OutlierCount(o), p), o,
                           truth.Centroid());
}

PartialView MakeProjectedView(const std::vector<Vector3d>& hits, const PartialViewOptions& o,
                              const Vector3d& fallback_center) {
  const std::size_t n = std::max<std::size_t>(o.num_points, 1);
  const std::size_t outliers = OutlierCount(o);
  const std::size_t inliers = n - outliers;
  std::vector<Vector3d> visible;
  visible.reserve(inliers);
  std::mt19937_64 rng(o.seed * 7919 + 1);
  if (hits.size() >= inliers) {
    for (std::size_t i : internal::RandomPermutationPrefix(hits.size(), inliers, o.seed * 7919 + 1))
      visible.push_back(hits[i]);
  } else if (!hits.empty()) {
    std::uniform_int_distribution<std::size_t> pick(0, hits.size() - 1);
    for (std::size_t i = 0; i < inliers; ++i) visible.push_back(hits[pick(rng)]);
  }
  return Corrupt(std::move(visible), o, outliers, fallback_center);
}

}  // namespace sq
