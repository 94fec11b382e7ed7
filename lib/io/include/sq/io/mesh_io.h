// Reading triangle meshes (the true shapes of the benchmark scenes, e.g. the YCB objects): Wavefront
// OBJ, STL (ascii and binary) and PLY (ascii and binary little-endian). The format is recognised by
// content. Polygons with more than three corners are split into a fan of triangles.
#pragma once

#include <string>

#include "sq/core/mesh.h"
#include "sq/core/status.h"

namespace sq {

// Reads `path`; kInvalidInput naming the file (and the line for OBJ/ascii STL) when it cannot be
// read, is malformed, indexes a vertex that does not exist, or holds no triangle.
Expected<TriangleMesh> ReadMesh(const std::string& path);
// The same on bytes in memory.
Expected<TriangleMesh> ParseMesh(const std::string& bytes, const std::string& name);

}  // namespace sq
