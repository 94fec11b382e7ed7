#include "sq/stereo/stereo_synthetic.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace sq {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Hash of a lattice point to [0, 1) (splitmix64 finaliser).
double LatticeValue(std::int64_t x, std::int64_t y, std::int64_t z, std::uint64_t seed) {
  std::uint64_t h = seed ^ (std::uint64_t(x) * 0x9E3779B97F4A7C15ull) ^ (std::uint64_t(y) * 0xC2B2AE3D27D4EB4Full) ^
                    (std::uint64_t(z) * 0x165667B19E3779F9ull);
  h ^= h >> 30;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 27;
  h *= 0x94D049BB133111EBull;
  h ^= h >> 31;
  return double(h >> 11) * (1.0 / 9007199254740992.0);
}

// Trilinear value noise with cells of `cell_m`.
double ValueNoise(const Vector3d& p, double cell_m, std::uint64_t seed) {
  const Vector3d q = p / cell_m;
  const Vector3d f = q.array().floor();
  const Vector3d t = q - f;
  const std::int64_t x = std::int64_t(f.x()), y = std::int64_t(f.y()), z = std::int64_t(f.z());
  double v = 0;
  for (int dz = 0; dz < 2; ++dz)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx) {
        const double w = (dx ? t.x() : 1 - t.x()) * (dy ? t.y() : 1 - t.y()) * (dz ? t.z() : 1 - t.z());
        v += w * LatticeValue(x + dx, y + dy, z + dz, seed);
      }
  return v;
}

// Texture in 0..1: three octaves from 2 mm to 8 mm cells (1.5-6 px at 0.6 m with f = 600 px).
double Texture(const Vector3d& p_world, std::uint64_t seed) {
  return 0.5 * ValueNoise(p_world, 0.002, seed) + 0.3 * ValueNoise(p_world, 0.004, seed + 1) +
         0.2 * ValueNoise(p_world, 0.008, seed + 2);
}

struct Hit {
  double t = kInf;
  bool object = false;
  Vector3d normal_world = Vector3d::UnitZ();
};

Hit Intersect(const SyntheticStereoScene& s, const Vector3d& o, const Vector3d& d) {
  Hit hit;
  // Table z = 0.
  if (d.z() < 0 && o.z() > 0) hit.t = -o.z() / d.z();
  // Ellipsoid: |A^-1 (o + t d - c)|^2 = 1.
  const Vector3d inv = s.object_semi_axes_m.cwiseInverse();
  const Vector3d oo = (o - s.object_center_world).cwiseProduct(inv), dd = d.cwiseProduct(inv);
  const double a = dd.squaredNorm(), b = 2 * oo.dot(dd), c = oo.squaredNorm() - 1;
  const double disc = b * b - 4 * a * c;
  if (disc >= 0) {
    const double t = (-b - std::sqrt(disc)) / (2 * a);
    if (t > 0 && t < hit.t) {
      hit.t = t;
      hit.object = true;
      const Vector3d p = o + t * d - s.object_center_world;
      hit.normal_world = p.cwiseProduct(inv.cwiseProduct(inv)).normalized();
    }
  }
  return hit;
}

SyntheticStereoScene DefaultScene() {
  SyntheticStereoScene s;
  // The left camera 0.5 m in front of the object and 0.4 m above the table, looking at a point
  // 5 cm above the table's origin.
  const Vector3d eye(0.0, -0.5, 0.4), target(0.0, 0.0, 0.05);
  const Vector3d z = (target - eye).normalized();
  const Vector3d x = z.cross(Vector3d::UnitZ()).normalized();  // image right
  const Vector3d y = z.cross(x);                               // image down
  s.world_from_left.linear().col(0) = x;
  s.world_from_left.linear().col(1) = y;
  s.world_from_left.linear().col(2) = z;
  s.world_from_left.translation() = eye;
  return s;
}

}  // namespace

double SyntheticStereoScene::RayDistance(const Vector3d& dir_left, bool* on_object) const {
  const Hit hit = Intersect(*this, world_from_left.translation(), world_from_left.linear() * dir_left.normalized());
  if (on_object) *on_object = hit.object;
  return hit.t;
}

SyntheticStereoPair RenderSyntheticStereoPair(const SyntheticStereoOptions& o) {
  SyntheticStereoPair pair;
  pair.scene = DefaultScene();
  const SyntheticStereoScene& s = pair.scene;
  const double cx = (o.width - 1) / 2.0, cy = (o.height - 1) / 2.0;
  const Matrix3d left_from_right_rot = Eigen::AngleAxisd(o.right_yaw_rad, Vector3d::UnitY()).toRotationMatrix();
  Isometry3d left_from_right = Isometry3d::Identity();
  left_from_right.linear() = left_from_right_rot;
  left_from_right.translation() = Vector3d(o.baseline_m, 0, 0);
  const Vector3d light = Vector3d(0.3, -0.4, 1.0).normalized();
  const int ss = std::clamp(o.supersample, 1, 4);
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> noise(0.0, std::max(0.0, o.noise_grey));

  auto render = [&](const Isometry3d& world_from_cam, Image* image, Image* mask, std::vector<float>* depth) {
    image->width = o.width;
    image->height = o.height;
    image->channels = 3;
    image->data.assign(std::size_t(o.width) * o.height * 3, 0);
    if (mask) {
      *mask = Image{o.width, o.height, 1, std::vector<std::uint8_t>(std::size_t(o.width) * o.height, 0)};
      depth->assign(std::size_t(o.width) * o.height, std::numeric_limits<float>::quiet_NaN());
    }
    const Vector3d origin = world_from_cam.translation();
    for (int v = 0; v < o.height; ++v) {
      for (int u = 0; u < o.width; ++u) {
        Vector3d rgb = Vector3d::Zero();
        for (int j = 0; j < ss; ++j) {
          for (int i = 0; i < ss; ++i) {
            const double pu = u + (i + 0.5) / ss - 0.5, pv = v + (j + 0.5) / ss - 0.5;
            const Vector3d d = world_from_cam.linear() * Vector3d((pu - cx) / o.focal_px, (pv - cy) / o.focal_px, 1.0).normalized();
            const Hit hit = Intersect(s, origin, d);
            if (!std::isfinite(hit.t)) continue;
            const Vector3d p = origin + hit.t * d;
            const double shade = 0.35 + 0.65 * std::max(0.0, hit.normal_world.dot(light));
            const double tex = Texture(p, o.seed + (hit.object ? 100 : 0));
            const Vector3d albedo = hit.object ? Vector3d(0.25 + 0.7 * tex, 0.15 + 0.3 * tex, 0.1 + 0.2 * tex)
                                               : Vector3d(0.2 + 0.6 * tex, 0.2 + 0.55 * tex, 0.25 + 0.5 * tex);
            rgb += 255.0 * shade * albedo;
          }
        }
        rgb /= double(ss * ss);
        std::uint8_t* px = image->row(v) + std::size_t(u) * 3;
        for (int c = 0; c < 3; ++c)  // B, G, R
          px[c] = std::uint8_t(std::clamp(std::lround(rgb(2 - c) + noise(rng)), 0L, 255L));
        if (mask) {
          const Vector3d d_cam = Vector3d((u - cx) / o.focal_px, (v - cy) / o.focal_px, 1.0);
          const Hit hit = Intersect(s, origin, world_from_cam.linear() * d_cam.normalized());
          if (std::isfinite(hit.t)) (*depth)[std::size_t(v) * o.width + u] = float(hit.t / d_cam.norm());
          if (hit.object) mask->row(v)[u] = 255;
        }
      }
    }
  };
  render(s.world_from_left, &pair.left, &pair.object_mask, &pair.depth_left_m);
  render(s.world_from_left * left_from_right, &pair.right, nullptr, nullptr);

  StereoCalibration& c = pair.calibration;
  c.width = o.width;
  c.height = o.height;
  Matrix3d k;
  k << o.focal_px, 0, cx, 0, o.focal_px, cy, 0, 0, 1;
  // The nearest surface (the table at the image's bottom edge) is about 0.45 m away: search
  // disparities up to f B / 0.4 m.
  c.num_disparities_hint = int(std::ceil(o.focal_px * o.baseline_m / 0.4));
  if (o.right_yaw_rad == 0.0) {
    c.rectified = true;
    c.focal_px = o.focal_px;
    c.cx_px = cx;
    c.cy_px = cy;
    c.baseline_m = o.baseline_m;
    c.doffs_px = 0.0;
  } else {
    c.K1 = c.K2 = k;
    c.D1 = c.D2 = std::vector<double>(5, 0.0);
    const Isometry3d right_from_left = left_from_right.inverse();
    c.R = right_from_left.linear();
    c.T = right_from_left.translation();
  }
  return pair;
}

}  // namespace sq
