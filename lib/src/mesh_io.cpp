#include "sq/mesh_io.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <sstream>

#include <pcl/PolygonMesh.h>
#include <pcl/conversions.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include "sq/file_io.h"

namespace sq {
namespace {

// OBJ and STL are parsed by hand: both are a few lines of grammar, and PCL reads OBJ through VTK
// with its texture machinery (slow for a 16k-triangle YCB mesh) and has no STL reader of its own.
Expected<TriangleMesh> ParseObj(const std::string& bytes, const std::string& name) {
  TriangleMesh mesh;
  std::istringstream in(bytes);
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto where = [&] { return name + ":" + std::to_string(line_no) + ": "; };
    if (line.size() < 2) continue;
    if (line[0] == 'v' && line[1] == ' ') {
      double x, y, z;
      if (std::sscanf(line.c_str() + 2, "%lf %lf %lf", &x, &y, &z) != 3 || !std::isfinite(x) || !std::isfinite(y) ||
          !std::isfinite(z))
        return InvalidInput(where() + "expected 'v x y z' with three finite numbers");
      mesh.vertices.emplace_back(x, y, z);
    } else if (line[0] == 'f' && line[1] == ' ') {
      std::istringstream f(line.substr(2));
      std::string corner;
      std::vector<int> ids;
      while (f >> corner) {
        // "i", "i/t", "i//n" or "i/t/n"; negative indices count back from the last vertex.
        char* end = nullptr;
        const long idx = std::strtol(corner.c_str(), &end, 10);
        if (end == corner.c_str() || idx == 0) return InvalidInput(where() + "bad face corner '" + corner + "'");
        const long resolved = idx > 0 ? idx - 1 : static_cast<long>(mesh.vertices.size()) + idx;
        if (resolved < 0 || resolved >= static_cast<long>(mesh.vertices.size()))
          return InvalidInput(where() + "face refers to vertex " + std::to_string(idx) + " of " +
                              std::to_string(mesh.vertices.size()));
        ids.push_back(static_cast<int>(resolved));
      }
      if (ids.size() < 3) return InvalidInput(where() + "a face needs at least 3 corners");
      for (std::size_t k = 1; k + 1 < ids.size(); ++k) mesh.triangles.push_back({ids[0], ids[k], ids[k + 1]});
    }
  }
  return mesh;
}

Expected<TriangleMesh> ParseStlAscii(const std::string& bytes, const std::string& name) {
  TriangleMesh mesh;
  std::istringstream in(bytes);
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const auto pos = line.find("vertex");
    if (pos == std::string::npos) continue;
    double x, y, z;
    if (std::sscanf(line.c_str() + pos + 6, "%lf %lf %lf", &x, &y, &z) != 3)
      return InvalidInput(name + ":" + std::to_string(line_no) + ": expected 'vertex x y z'");
    mesh.vertices.emplace_back(x, y, z);
  }
  if (mesh.vertices.size() % 3 != 0) return InvalidInput(name + ": vertex count is not a multiple of 3");
  for (int i = 0; i + 2 < static_cast<int>(mesh.vertices.size()); i += 3) mesh.triangles.push_back({i, i + 1, i + 2});
  return mesh;
}

Expected<TriangleMesh> ParseStlBinary(const std::string& bytes, const std::string& name) {
  std::uint32_t count = 0;
  std::memcpy(&count, bytes.data() + 80, 4);
  if (bytes.size() < 84 + std::size_t(count) * 50)
    return InvalidInput(name + ": binary STL declares " + std::to_string(count) + " triangles but is truncated");
  TriangleMesh mesh;
  mesh.vertices.reserve(3 * std::size_t(count));
  for (std::uint32_t t = 0; t < count; ++t) {
    const char* rec = bytes.data() + 84 + std::size_t(t) * 50 + 12;  // skip the normal
    for (int v = 0; v < 3; ++v) {
      float xyz[3];
      std::memcpy(xyz, rec + 12 * v, 12);
      mesh.vertices.emplace_back(xyz[0], xyz[1], xyz[2]);
    }
    const int i = static_cast<int>(3 * t);
    mesh.triangles.push_back({i, i + 1, i + 2});
  }
  return mesh;
}

Expected<TriangleMesh> ParsePly(const std::string& bytes, const std::string& name) {
  const std::string tmp = MakeTemporaryPath(".ply");
  SQ_RETURN_IF_ERROR(WriteFileAtomically(tmp, bytes));
  pcl::PolygonMesh poly;
  const int rc = pcl::io::loadPLYFile(tmp, poly);
  std::remove(tmp.c_str());
  if (rc < 0) return InvalidInput(name + ": PCL could not read the PLY mesh");
  pcl::PointCloud<pcl::PointXYZ> cloud;
  pcl::fromPCLPointCloud2(poly.cloud, cloud);
  TriangleMesh mesh;
  for (const auto& p : cloud) mesh.vertices.emplace_back(p.x, p.y, p.z);
  for (const auto& poly_face : poly.polygons) {
    const auto& v = poly_face.vertices;
    for (std::size_t k = 1; k + 1 < v.size(); ++k) {
      const long ids[3] = {long(v[0]), long(v[k]), long(v[k + 1])};
      for (long id : ids)
        if (id < 0 || id >= long(mesh.vertices.size())) return InvalidInput(name + ": face refers to a missing vertex");
      mesh.triangles.push_back({int(ids[0]), int(ids[1]), int(ids[2])});
    }
  }
  return mesh;
}

}  // namespace

Expected<TriangleMesh> ParseMesh(const std::string& bytes, const std::string& name) {
  Expected<TriangleMesh> mesh = InvalidInput(name + ": not an OBJ, STL or PLY mesh");
  if (bytes.compare(0, 4, "ply\n") == 0 || bytes.compare(0, 5, "ply\r\n") == 0) {
    mesh = ParsePly(bytes, name);
  } else if (bytes.size() >= 84 && [&] {
               std::uint32_t n = 0;
               std::memcpy(&n, bytes.data() + 80, 4);
               return bytes.size() == 84 + std::size_t(n) * 50;  // exact size: binary STL
             }()) {
    mesh = ParseStlBinary(bytes, name);
  } else if (bytes.compare(0, 5, "solid") == 0) {
    mesh = ParseStlAscii(bytes, name);
  } else if (bytes.find("\nv ") != std::string::npos || bytes.compare(0, 2, "v ") == 0) {
    mesh = ParseObj(bytes, name);
  }
  if (!mesh.ok()) return mesh;
  if (mesh->triangles.empty()) return InvalidInput(name + ": the mesh holds no triangle");
  return mesh;
}

Expected<TriangleMesh> ReadMesh(const std::string& path) {
  Expected<std::string> bytes = ReadFileBytes(path);
  if (!bytes.ok()) return bytes.status();
  return ParseMesh(*bytes, DisplayName(path));
}

}  // namespace sq
