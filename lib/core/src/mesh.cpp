#include "sq/core/mesh.h"

#include <algorithm>
#include <cstring>
#include <random>

#include "sq/core/random_draws.h"

namespace sq {

double TriangleMesh::Area() const {
  double area = 0.0;
  for (const auto& t : triangles)
    area += 0.5 * (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]).norm();
  return area;
}

void TriangleMesh::Append(const TriangleMesh& other) {
  const int offset = static_cast<int>(vertices.size());
  const bool had_colors = !colors.empty() || vertices.empty();
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (const auto& t : other.triangles) triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  if (had_colors && !other.colors.empty()) {
    colors.insert(colors.end(), other.colors.begin(), other.colors.end());
  } else if (!colors.empty() || !other.colors.empty()) {
    // Mixed coloured and plain parts: plain parts become grey.
    colors.resize(offset, {200, 200, 200});
    if (other.colors.empty())
      colors.resize(vertices.size(), {200, 200, 200});
    else
      colors.insert(colors.end(), other.colors.begin(), other.colors.end());
  }
}

void TriangleMesh::Paint(std::uint8_t r, std::uint8_t g, std::uint8_t b) { colors.assign(vertices.size(), {r, g, b}); }

std::vector<Eigen::Vector3d> SampleMeshUniform(const TriangleMesh& mesh, std::size_t count, std::uint64_t seed) {
  std::vector<Eigen::Vector3d> out;
  if (mesh.triangles.empty() || count == 0) return out;
  std::vector<double> cdf(mesh.triangles.size());
  double total = 0.0;
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto& t = mesh.triangles[i];
    total += 0.5 * (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]).norm();
    cdf[i] = total;
  }
  if (!(total > 0.0)) return out;
  std::mt19937_64 rng(seed);
  // Raw 53-bit uniforms (random_draws.h): the same seed gives the same points with any standard library.
  auto uniform = [&rng]() { return internal::Uniform(rng); };
  out.reserve(count);
  for (std::size_t k = 0; k < count; ++k) {
    const double pick = uniform() * total;
    const std::size_t i = std::min<std::size_t>(std::lower_bound(cdf.begin(), cdf.end(), pick) - cdf.begin(),
                                                cdf.size() - 1);
    const auto& t = mesh.triangles[i];
    double r1 = uniform(), r2 = uniform();
    if (r1 + r2 > 1.0) {  // fold the unit square onto the triangle
      r1 = 1.0 - r1;
      r2 = 1.0 - r2;
    }
    out.push_back(mesh.vertices[t[0]] + r1 * (mesh.vertices[t[1]] - mesh.vertices[t[0]]) +
                  r2 * (mesh.vertices[t[2]] - mesh.vertices[t[0]]));
  }
  return out;
}

TriangleMesh MakeSegmentMesh(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double thickness) {
  TriangleMesh m;
  const Eigen::Vector3d axis = to - from;
  const double len = axis.norm();
  if (len <= 0.0) return m;
  const Eigen::Vector3d d = axis / len;
  const Eigen::Vector3d helper = std::abs(d.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d u = d.cross(helper).normalized() * (thickness / 2.0);
  const Eigen::Vector3d v = d.cross(u).normalized() * (thickness / 2.0);
  for (const Eigen::Vector3d& end : {from, to})
    for (int s : {0, 1, 2, 3}) m.vertices.push_back(end + ((s & 1) ? u : -u) + ((s & 2) ? v : -v));
  // Cube faces over the 8 corners (bit 0: u sign, bit 1: v sign, +4: far end).
  const int faces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
  for (const auto& f : faces) {
    m.triangles.push_back({f[0], f[1], f[2]});
    m.triangles.push_back({f[0], f[2], f[3]});
  }
  return m;
}

std::string EncodePlyMesh(const TriangleMesh& mesh) {
  const bool color = !mesh.colors.empty() && mesh.colors.size() == mesh.vertices.size();
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment written by the superquadric grasping toolkit\n";
  out += "element vertex " + std::to_string(mesh.vertices.size()) + "\n";
  out += "property float x\nproperty float y\nproperty float z\n";
  if (color) out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out += "element face " + std::to_string(mesh.triangles.size()) + "\n";
  out += "property list uchar int vertex_indices\nend_header\n";
  auto put = [&out](const void* p, std::size_t n) { out.append(static_cast<const char*>(p), n); };
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const float xyz[3] = {static_cast<float>(mesh.vertices[i].x()), static_cast<float>(mesh.vertices[i].y()),
                          static_cast<float>(mesh.vertices[i].z())};
    put(xyz, sizeof xyz);  // x86/ARM hosts are little-endian, as the header says
    if (color) put(mesh.colors[i].data(), 3);
  }
  for (const auto& t : mesh.triangles) {
    const unsigned char three = 3;
    put(&three, 1);
    const std::int32_t idx[3] = {t[0], t[1], t[2]};
    put(idx, sizeof idx);
  }
  return out;
}

}  // namespace sq
