#include "sq/core/superquadric.h"

#include <cmath>
#include <random>
#include <string>

namespace sq {
namespace {

// |t|^p for p > 0, 0 at t = 0.
inline double AbsPow(double t, double p) { return t == 0.0 ? 0.0 : std::pow(std::abs(t), p); }

// t ln|t| style products vanish at 0: x^p ln x -> 0 as x -> 0 for p > 0.
inline double SafeLog(double t) { return t == 0.0 ? 0.0 : std::log(std::abs(t)); }

}  // namespace

Isometry3d Superquadric::WorldFromObjectPose() const {
  Isometry3d pose = Isometry3d::Identity();
  pose.linear() = rotation;
  pose.translation() = center;
  return pose;
}

double Superquadric::Volume() const {
  // V = 2 a1 a2 a3 e1 e2 B(e1/2 + 1, e1) B(e2/2, e2/2) (Jaklic, Leonardis, Solina 2000, Eq. 2.60),
  // with B(x, y) = G(x) G(y) / G(x + y).
  auto beta = [](double x, double y) { return std::exp(std::lgamma(x) + std::lgamma(y) - std::lgamma(x + y)); };
  const double e1 = epsilon[0], e2 = epsilon[1];
  return 2.0 * size.prod() * e1 * e2 * beta(e1 / 2.0 + 1.0, e1) * beta(e2 / 2.0, e2 / 2.0);
}

Status ValidateSuperquadric(const Superquadric& s) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(s.size[i]) || s.size[i] <= 0.0)
      return InvalidInput("size[" + std::to_string(i) + "]: expected a finite semi-axis > 0, got " +
                          std::to_string(s.size[i]));
  }
  for (int i = 0; i < 2; ++i) {
    if (!std::isfinite(s.epsilon[i]) || s.epsilon[i] <= 0.0 || s.epsilon[i] >= 2.0)
      return InvalidInput("epsilon[" + std::to_string(i) + "]: expected an exponent in (0, 2), got " +
                          std::to_string(s.epsilon[i]));
  }
  if (!s.center.allFinite()) return InvalidInput("center: expected 3 finite numbers");
  if (!IsRotation(s.rotation, 1e-6)) return InvalidInput("rotation: expected an orthonormal matrix with det +1");
  return Status::Ok();
}

double InsideOutside(const Vector3d& a, const Eigen::Vector2d& e, const Vector3d& p) {
  const double g = AbsPow(p.x() / a.x(), 2.0 / e[1]) + AbsPow(p.y() / a.y(), 2.0 / e[1]);
  return AbsPow(g, e[1] / e[0]) + AbsPow(p.z() / a.z(), 2.0 / e[0]);
}

double InsideOutside(const Superquadric& s, const Vector3d& p_world) {
  return InsideOutside(s.size, s.epsilon, s.ObjectFromWorld(p_world));
}

InsideOutsideDerivatives InsideOutsideWithDerivatives(const Vector3d& a, const Eigen::Vector2d& e,
                                                      const Vector3d& p) {
  // With u = |x/a1|^(2/e2), v = |y/a2|^(2/e2), w = |z/a3|^(2/e1), G = u + v, F = G^(e2/e1) + w:
  //   dF/dx  = (2/e1) G^(e2/e1 - 1) u / x          dF/da1 = -(2/e1) G^(e2/e1 - 1) u / a1
  //   dF/dz  = (2/e1) w / z                        dF/da3 = -(2/e1) w / a3
  //   dF/de1 = -(e2/e1^2) G^(e2/e1) ln G - (2/e1^2) w ln|z/a3|
  //   dF/de2 = G^(e2/e1) [ ln G / e1 - (2/(e1 e2)) (u ln|x/a1| + v ln|y/a2|) / G ]
  // u / x is written sign(x) |x/a1|^(2/e2 - 1) / a1 so that it stays finite at x = 0.
  const double e1 = e[0], e2 = e[1];
  const double xs = p.x() / a.x(), ys = p.y() / a.y(), zs = p.z() / a.z();
  const double px = 2.0 / e2, pz = 2.0 / e1;
  const double u = AbsPow(xs, px), v = AbsPow(ys, px), w = AbsPow(zs, pz);
  const double g = u + v;
  const double q = e2 / e1;
  const double gq = AbsPow(g, q);
  // G^(q - 1); q - 1 may be negative, but then u, v -> 0 with G and the products stay bounded
  // (u / G <= 1); compute the product u * G^(q-1) as gq * (u / G).
  const double ux = xs == 0.0 ? 0.0 : std::copysign(AbsPow(xs, px - 1.0), xs) / a.x();  // u / x
  const double vy = ys == 0.0 ? 0.0 : std::copysign(AbsPow(ys, px - 1.0), ys) / a.y();  // v / y
  const double wz = zs == 0.0 ? 0.0 : std::copysign(AbsPow(zs, pz - 1.0), zs) / a.z();  // w / z
  const double gq_over_g = g > 0.0 ? gq / g : 0.0;

  InsideOutsideDerivatives d;
  d.value = gq + w;
  d.d_point.x() = (2.0 / e1) * gq_over_g * ux;
  d.d_point.y() = (2.0 / e1) * gq_over_g * vy;
  d.d_point.z() = (2.0 / e1) * wz;
  d.d_size.x() = -(2.0 / e1) * gq_over_g * u / a.x();
  d.d_size.y() = -(2.0 / e1) * gq_over_g * v / a.y();
  d.d_size.z() = -(2.0 / e1) * w / a.z();
  const double log_g = g > 0.0 ? std::log(g) : 0.0;
  d.d_epsilon[0] = -(e2 / (e1 * e1)) * gq * log_g - (2.0 / (e1 * e1)) * w * SafeLog(zs);
  d.d_epsilon[1] = gq * log_g / e1 - (2.0 / (e1 * e2)) * gq_over_g * (u * SafeLog(xs) + v * SafeLog(ys));
  return d;
}

double RadialDistance(const Vector3d& a, const Eigen::Vector2d& e, const Vector3d& p) {
  const double f = InsideOutside(a, e, p);
  if (!(f > 0.0)) return p.norm() > 0.0 ? p.norm() : a.minCoeff();  // the centre itself
  return p.norm() * std::abs(1.0 - std::pow(f, -e[0] / 2.0));
}

Vector3d RadialSurfacePoint(const Vector3d& a, const Eigen::Vector2d& e, const Vector3d& d) {
  const double f = InsideOutside(a, e, d);
  return d * std::pow(f, -e[0] / 2.0);
}

Vector3d SurfaceNormal(const Vector3d& a, const Eigen::Vector2d& e, const Vector3d& p) {
  Vector3d g = InsideOutsideWithDerivatives(a, e, p).d_point;
  const double n = g.norm();
  if (n > 0.0 && std::isfinite(n)) return g / n;
  return p.normalized();
}

TriangleMesh MeshSuperquadric(const Superquadric& s, int n) {
  if (n < 1) n = 1;
  TriangleMesh mesh;
  mesh.vertices.reserve(6 * (n + 1) * (n + 1));
  mesh.triangles.reserve(12 * n * n);
  // Each cube face: a fixed axis k at sign sgn, the other two (i, j) chosen so that (i, j, k) is
  // right-handed times sgn, which makes every triangle counter-clockwise from outside.
  for (int k = 0; k < 3; ++k) {
    for (int sgn : {1, -1}) {
      const int i = (k + 1) % 3, j = (k + 2) % 3;
      const int base = static_cast<int>(mesh.vertices.size());
      for (int r = 0; r <= n; ++r) {
        for (int c = 0; c <= n; ++c) {
          Vector3d cube;
          cube[k] = sgn;
          cube[i] = -1.0 + 2.0 * c / n;
          cube[j] = -1.0 + 2.0 * r / n;
          const Vector3d dir = cube.cwiseProduct(s.size);
          mesh.vertices.push_back(s.WorldFromObject(RadialSurfacePoint(s.size, s.epsilon, dir)));
        }
      }
      for (int r = 0; r < n; ++r) {
        for (int c = 0; c < n; ++c) {
          const int v00 = base + r * (n + 1) + c, v01 = v00 + 1, v10 = v00 + (n + 1), v11 = v10 + 1;
          if (sgn > 0) {
            mesh.triangles.push_back({v00, v01, v11});
            mesh.triangles.push_back({v00, v11, v10});
          } else {
            mesh.triangles.push_back({v00, v11, v01});
            mesh.triangles.push_back({v00, v10, v11});
          }
        }
      }
    }
  }
  return mesh;
}

std::vector<Vector3d> SampleSurfaceUniform(const Superquadric& s, std::size_t count, std::uint64_t seed) {
  // A finer mesh than needed for display keeps the chord error small before the radial projection.
  const TriangleMesh mesh = MeshSuperquadric(s, 64);
  std::vector<Vector3d> points = SampleMeshUniform(mesh, count, seed);
  for (Vector3d& p : points) {
    const Vector3d p_object = s.ObjectFromWorld(p);
    if (p_object.squaredNorm() > 0.0) p = s.WorldFromObject(RadialSurfacePoint(s.size, s.epsilon, p_object));
  }
  return points;
}

}  // namespace sq
