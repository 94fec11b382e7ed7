#include "sq/io/mesh_io.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <vector>

#include "sq/io/file_io.h"

namespace sq {
namespace {

// Calls `parse_line(line, where)` for every line of `bytes`, `where` the "name:line: " prefix of
// a message; stops at the first error.
template <typename ParseLine>
Status ForEachLine(const std::string& bytes, const std::string& name, ParseLine parse_line) {
  std::istringstream in(bytes);
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    SQ_RETURN_IF_ERROR(parse_line(line, name + ":" + std::to_string(line_no) + ": "));
  }
  return Status::Ok();
}

// OBJ and STL are parsed by hand: both are a few lines of grammar, and PCL reads OBJ through VTK
// with its texture machinery (slow for a 16k-triangle YCB mesh) and has no STL reader of its own.
Expected<TriangleMesh> ParseObj(const std::string& bytes, const std::string& name) {
  TriangleMesh mesh;
  SQ_RETURN_IF_ERROR(ForEachLine(bytes, name, [&mesh](const std::string& line, const std::string& where) -> Status {
    if (line.size() < 2) return Status::Ok();
    if (line[0] == 'v' && line[1] == ' ') {
      double x, y, z;
      if (std::sscanf(line.c_str() + 2, "%lf %lf %lf", &x, &y, &z) != 3 || !std::isfinite(x) || !std::isfinite(y) ||
          !std::isfinite(z))
        return InvalidInput(where + "expected 'v x y z' with three finite numbers");
      mesh.vertices.emplace_back(x, y, z);
    } else if (line[0] == 'f' && line[1] == ' ') {
      std::istringstream f(line.substr(2));
      std::string corner;
      std::vector<int> ids;
      while (f >> corner) {
        // "i", "i/t", "i//n" or "i/t/n"; negative indices count back from the last vertex.
        char* end = nullptr;
        const long idx = std::strtol(corner.c_str(), &end, 10);
        if (end == corner.c_str() || idx == 0) return InvalidInput(where + "bad face corner '" + corner + "'");
        const long resolved = idx > 0 ? idx - 1 : static_cast<long>(mesh.vertices.size()) + idx;
        if (resolved < 0 || resolved >= static_cast<long>(mesh.vertices.size()))
          return InvalidInput(where + "face refers to vertex " + std::to_string(idx) + " of " +
                              std::to_string(mesh.vertices.size()));
        ids.push_back(static_cast<int>(resolved));
      }
      if (ids.size() < 3) return InvalidInput(where + "a face needs at least 3 corners");
      for (std::size_t k = 1; k + 1 < ids.size(); ++k) mesh.triangles.push_back({ids[0], ids[k], ids[k + 1]});
    }
    return Status::Ok();
  }));
  return mesh;
}

Expected<TriangleMesh> ParseStlAscii(const std::string& bytes, const std::string& name) {
  TriangleMesh mesh;
  SQ_RETURN_IF_ERROR(ForEachLine(bytes, name, [&mesh](const std::string& line, const std::string& where) -> Status {
    const auto pos = line.find("vertex");
    if (pos == std::string::npos) return Status::Ok();
    double x, y, z;
    if (std::sscanf(line.c_str() + pos + 6, "%lf %lf %lf", &x, &y, &z) != 3 || !std::isfinite(x) ||
        !std::isfinite(y) || !std::isfinite(z))
      return InvalidInput(where + "expected 'vertex x y z' with three finite numbers");
    mesh.vertices.emplace_back(x, y, z);
    return Status::Ok();
  }));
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

// PLY by hand too: the library does not link PCL's I/O (it would load VTK into every tool), and a
// mesh needs only the vertex coordinates and the face lists.
struct PlyProperty {
  std::string name, type, count_type;  // count_type set for a list
};
struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
};

std::size_t PlyTypeSize(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

double PlyBinaryValue(const char* p, const std::string& t) {
  auto get = [p](auto v) {
    std::memcpy(&v, p, sizeof v);
    return static_cast<double>(v);
  };
  if (t == "char" || t == "int8") return get(std::int8_t{});
  if (t == "uchar" || t == "uint8") return get(std::uint8_t{});
  if (t == "short" || t == "int16") return get(std::int16_t{});
  if (t == "ushort" || t == "uint16") return get(std::uint16_t{});
  if (t == "int" || t == "int32") return get(std::int32_t{});
  if (t == "uint" || t == "uint32") return get(std::uint32_t{});
  if (t == "float" || t == "float32") return get(float{});
  return get(double{});
}

Expected<TriangleMesh> ParsePly(const std::string& bytes, const std::string& name) {
  const std::size_t header_end = bytes.find("end_header");
  if (header_end == std::string::npos) return InvalidInput(name + ": PLY header has no end_header");
  std::size_t body = bytes.find('\n', header_end);
  if (body == std::string::npos) return InvalidInput(name + ": PLY file ends after its header");
  ++body;
  std::istringstream header(bytes.substr(0, header_end));
  std::string line, format;
  std::vector<PlyElement> elements;
  while (std::getline(header, line)) {
    std::istringstream w(line);
    std::string key;
    w >> key;
    if (key == "format") {
      w >> format;
    } else if (key == "element") {
      PlyElement e;
      w >> e.name >> e.count;
      if (!w) return InvalidInput(name + ": bad PLY element line '" + line + "'");
      elements.push_back(e);
    } else if (key == "property") {
      if (elements.empty()) return InvalidInput(name + ": PLY property before any element");
      PlyProperty p;
      w >> p.type;
      if (p.type == "list") w >> p.count_type >> p.type;
      w >> p.name;
      if (!w || PlyTypeSize(p.type) == 0 || (!p.count_type.empty() && PlyTypeSize(p.count_type) == 0))
        return InvalidInput(name + ": bad PLY property line '" + line + "'");
      elements.back().properties.push_back(p);
    }
  }
  const bool ascii = format == "ascii";
  if (!ascii && format != "binary_little_endian")
    return InvalidInput(name + ": PLY format '" + format + "' is not supported (ascii, binary_little_endian)");
  TriangleMesh mesh;
  std::istringstream text(ascii ? bytes.substr(body) : std::string());
  std::size_t pos = body;
  auto next = [&](const std::string& type, double* v) -> bool {
    if (ascii) return static_cast<bool>(text >> *v);
    const std::size_t size = PlyTypeSize(type);
    if (pos + size > bytes.size()) return false;
    *v = PlyBinaryValue(bytes.data() + pos, type);
    pos += size;
    return true;
  };
  const auto truncated = [&](const std::string& element) { return InvalidInput(name + ": PLY " + element + " data is truncated"); };
  for (const PlyElement& e : elements) {
    for (std::size_t i = 0; i < e.count; ++i) {
      Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
      for (const PlyProperty& p : e.properties) {
        if (p.count_type.empty()) {
          double v;
          if (!next(p.type, &v)) return truncated(e.name);
          if (e.name == "vertex" && (p.name == "x" || p.name == "y" || p.name == "z")) xyz[p.name[0] - 'x'] = v;
          continue;
        }
        double n;
        if (!next(p.count_type, &n) || n < 0 || n > 1e6) return truncated(e.name);
        std::vector<int> ids;
        for (int k = 0; k < static_cast<int>(n); ++k) {
          double v;
          if (!next(p.type, &v)) return truncated(e.name);
          ids.push_back(static_cast<int>(v));
        }
        if (e.name != "face" || (p.name != "vertex_indices" && p.name != "vertex_index")) continue;
        for (int id : ids)
          if (id < 0 || id >= static_cast<int>(mesh.vertices.size()))
            return InvalidInput(name + ": PLY face " + std::to_string(i) + " refers to a missing vertex");
        for (std::size_t k = 1; k + 1 < ids.size(); ++k) mesh.triangles.push_back({ids[0], ids[k], ids[k + 1]});
      }
      if (e.name == "vertex") {
        if (!xyz.allFinite()) return InvalidInput(name + ": PLY vertex " + std::to_string(i) + " is not finite");
        mesh.vertices.push_back(xyz);
      }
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
