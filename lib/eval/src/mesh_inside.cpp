#include "sq/eval/mesh_inside.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <Eigen/Geometry>  // cross()

namespace sq {

MeshInsideTest::MeshInsideTest(TriangleMesh mesh_in) : mesh_(std::move(mesh_in)) {
  const TriangleMesh& mesh = mesh_;
  lo_ = Eigen::Vector3d::Constant(1e300);
  hi_ = Eigen::Vector3d::Constant(-1e300);
  for (const auto& v : mesh.vertices) {
    lo_ = lo_.cwiseMin(v);
    hi_ = hi_.cwiseMax(v);
  }
  const int bins = std::clamp(static_cast<int>(std::sqrt(mesh.triangles.size() / 4.0)), 1, 256);
  for (int axis = 0; axis < 3; ++axis) {
    AxisGrid& g = grids_[axis];
    g.u = (axis + 1) % 3;
    g.v = (axis + 2) % 3;
    g.bins = bins;
    g.lo = Eigen::Vector2d(lo_[g.u], lo_[g.v]);
    g.cell = Eigen::Vector2d(std::max(hi_[g.u] - lo_[g.u], 1e-12) / bins, std::max(hi_[g.v] - lo_[g.v], 1e-12) / bins);
    g.triangles.assign(std::size_t(bins) * bins, {});
    for (int t = 0; t < static_cast<int>(mesh.triangles.size()); ++t) {
      double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
      for (int c = 0; c < 3; ++c) {
        const auto& p = mesh.vertices[mesh.triangles[t][c]];
        umin = std::min(umin, p[g.u]);
        umax = std::max(umax, p[g.u]);
        vmin = std::min(vmin, p[g.v]);
        vmax = std::max(vmax, p[g.v]);
      }
      const auto bin = [&](double x, double lo, double cell) {
        return std::clamp(static_cast<int>(std::floor((x - lo) / cell)), 0, bins - 1);
      };
      for (int i = bin(umin, g.lo[0], g.cell[0]); i <= bin(umax, g.lo[0], g.cell[0]); ++i)
        for (int j = bin(vmin, g.lo[1], g.cell[1]); j <= bin(vmax, g.lo[1], g.cell[1]); ++j)
          g.triangles[std::size_t(j) * bins + i].push_back(t);
    }
  }
}

int MeshInsideTest::Crossings(const Eigen::Vector3d& p, int axis) const {
  const AxisGrid& g = grids_[axis];
  const double pu = p[g.u], pv = p[g.v];
  const int i = static_cast<int>(std::floor((pu - g.lo[0]) / g.cell[0]));
  const int j = static_cast<int>(std::floor((pv - g.lo[1]) / g.cell[1]));
  if (i < 0 || j < 0 || i >= g.bins || j >= g.bins) return 0;
  int crossings = 0;
  for (int t : g.triangles[std::size_t(j) * g.bins + i]) {
    const auto& tri = mesh_.triangles[t];
    const Eigen::Vector3d& a = mesh_.vertices[tri[0]];
    const Eigen::Vector3d& b = mesh_.vertices[tri[1]];
    const Eigen::Vector3d& c = mesh_.vertices[tri[2]];
    // 2-D edge functions of the projected triangle; the half-open rule (>= on one side, > on the
    // other) counts a ray through a shared edge once, not twice.
    const auto edge = [&](const Eigen::Vector3d& s, const Eigen::Vector3d& e) {
      return (e[g.u] - s[g.u]) * (pv - s[g.v]) - (e[g.v] - s[g.v]) * (pu - s[g.u]);
    };
    const double w0 = edge(b, c), w1 = edge(c, a), w2 = edge(a, b);
    const bool pos = (w0 > 0 || (w0 == 0 && b[g.u] < c[g.u])) && (w1 > 0 || (w1 == 0 && c[g.u] < a[g.u])) &&
                     (w2 > 0 || (w2 == 0 && a[g.u] < b[g.u]));
    const bool neg = (w0 < 0 || (w0 == 0 && b[g.u] > c[g.u])) && (w1 < 0 || (w1 == 0 && c[g.u] > a[g.u])) &&
                     (w2 < 0 || (w2 == 0 && a[g.u] > b[g.u]));
    if (!pos && !neg) continue;
    const double sum = w0 + w1 + w2;
    if (sum == 0.0) continue;  // triangle seen edge-on
    const double hit = (w0 * a[axis] + w1 * b[axis] + w2 * c[axis]) / sum;
    if (hit > p[axis]) ++crossings;
  }
  return crossings;
}

bool MeshInsideTest::Contains(const Eigen::Vector3d& p) const {
  if ((p.array() < lo_.array()).any() || (p.array() > hi_.array()).any()) return false;
  int votes = 0;
  for (int axis = 0; axis < 3; ++axis) votes += Crossings(p, axis) % 2;
  return votes >= 2;
}

MeshMassProperties ComputeMassProperties(const TriangleMesh& mesh) {
  MeshMassProperties m;
  if (mesh.vertices.empty()) return m;
  // Signed tetrahedra (o, a, b, c) with o a vertex of the mesh (for precision, not the origin):
  // volume = sum det / 6, centroid = sum det * (o + a + b + c) / 4 / sum det.
  const Eigen::Vector3d o = mesh.vertices.front();
  double six_volume = 0.0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]] - o, b = mesh.vertices[t[1]] - o, c = mesh.vertices[t[2]] - o;
    const double det = a.dot(b.cross(c));
    six_volume += det;
    moment += det * (a + b + c) / 4.0;
  }
  m.volume = six_volume / 6.0;
  m.centroid = std::abs(six_volume) > 0 ? Eigen::Vector3d(o + moment / six_volume) : o;
  return m;
}

}  // namespace sq
