// Mesh reading and point-in-mesh tests: the true shapes of the benchmark scenes.
#include <gtest/gtest.h>

#include <cstring>

#include "sq/eval/mesh_inside.h"
#include "sq/io/file_io.h"
#include "sq/io/mesh_io.h"
#include "test_support.h"

namespace sq::eval_mesh_test {
namespace {

// The box [-1, 1] x [-2, 2] x [-3, 3] as an OBJ with quads, outward counter-clockwise faces.
const char* kBoxObj =
    "# box\nv -1 -2 -3\nv 1 -2 -3\nv 1 2 -3\nv -1 2 -3\nv -1 -2 3\nv 1 -2 3\nv 1 2 3\nv -1 2 3\n"
    "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4/1/1 1/2/2 5/3/3 8/4/4\n";

TEST(MeshIo, ObjQuadsBecomeTrianglesAndBadIndicesAreErrors) {
  auto mesh = ParseMesh(kBoxObj, "box.obj");
  ASSERT_TRUE(mesh.ok()) << mesh.status().message();
  EXPECT_EQ(mesh->vertices.size(), 8u);
  EXPECT_EQ(mesh->triangles.size(), 12u);
  EXPECT_NEAR(mesh->Area(), 2 * (2 * 4 + 2 * 6 + 4 * 6), 1e-12);
  auto bad = ParseMesh("v 0 0 0\nv 1 0 0\nf 1 2 3\n", "bad.obj");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("bad.obj:3"), std::string::npos) << bad.status().message();
  EXPECT_FALSE(ParseMesh("v 0 0 0\n", "empty.obj").ok());  // no triangle
  EXPECT_FALSE(ParseMesh("hello", "junk").ok());
}

TEST(MeshIo, StlAsciiBinaryAndPlyAgree) {
  auto box = ParseMesh(kBoxObj, "box.obj");
  ASSERT_TRUE(box.ok());
  std::string ascii = "solid box\n", binary(80, '\0');
  const std::uint32_t n = static_cast<std::uint32_t>(box->triangles.size());
  binary.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : box->triangles) {
    ascii += "facet normal 0 0 0\nouter loop\n";
    binary.append(12, '\0');
    for (int k = 0; k < 3; ++k) {
      const auto& v = box->vertices[t[k]];
      ascii += "vertex " + std::to_string(v.x()) + " " + std::to_string(v.y()) + " " + std::to_string(v.z()) + "\n";
      const float f[3] = {float(v.x()), float(v.y()), float(v.z())};
      binary.append(reinterpret_cast<const char*>(f), 12);
    }
    ascii += "endloop\nendfacet\n";
    binary.append(2, '\0');
  }
  ascii += "endsolid box\n";
  for (const auto& bytes : {ascii, binary, EncodePlyMesh(*box)}) {
    auto m = ParseMesh(bytes, "box");
    ASSERT_TRUE(m.ok()) << m.status().message();
    EXPECT_EQ(m->triangles.size(), 12u);
    EXPECT_NEAR(m->Area(), box->Area(), 1e-5);
    EXPECT_NEAR(ComputeMassProperties(*m).volume, 48.0, 1e-4);
  }
  // ASCII PLY with a quad, extra properties and a colour list.
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar red\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0 9\n1 0 0 9\n1 1 0 9\n0 1 0 9\n4 0 1 2 3\n";
  auto quad = ParseMesh(ply, "quad.ply");
  ASSERT_TRUE(quad.ok()) << quad.status().message();
  EXPECT_EQ(quad->triangles.size(), 2u);
  EXPECT_NEAR(quad->Area(), 1.0, 1e-12);
  EXPECT_FALSE(ParseMesh(ply.substr(0, ply.size() - 4), "cut.ply").ok());
  std::string bad_index = ply;
  bad_index.replace(bad_index.rfind("3\n"), 2, "7\n");
  EXPECT_FALSE(ParseMesh(bad_index, "bad.ply").ok());
  // A truncated binary STL is not mistaken for anything else.
  EXPECT_FALSE(ParseMesh(binary.substr(0, binary.size() - 10), "cut.stl").ok());
  // A non-finite ASCII STL vertex is refused with the file and line, like an OBJ one.
  const auto nan_stl = ParseMesh("solid t\nfacet normal 0 0 1\nouter loop\nvertex nan 0 0\n", "nan.stl");
  ASSERT_FALSE(nan_stl.ok());
  EXPECT_NE(nan_stl.status().message().find("nan.stl:4: "), std::string::npos) << nan_stl.status().message();
}

TEST(MeshInside, BoxVolumeCentroidAndContainment) {
  auto box = ParseMesh(kBoxObj, "box.obj");
  ASSERT_TRUE(box.ok());
  for (auto& v : box->vertices) v += Eigen::Vector3d(5, 0, 0);
  const MeshMassProperties m = ComputeMassProperties(*box);
  EXPECT_NEAR(m.volume, 48.0, 1e-9);
  EXPECT_NEAR((m.centroid - Eigen::Vector3d(5, 0, 0)).norm(), 0.0, 1e-9);
  MeshInsideTest inside(*box);
  EXPECT_TRUE(inside.Contains({5, 0, 0}));
  EXPECT_TRUE(inside.Contains({5.9, 1.9, 2.9}));
  EXPECT_FALSE(inside.Contains({6.1, 0, 0}));
  EXPECT_FALSE(inside.Contains({5, 2.1, 0}));
  EXPECT_FALSE(inside.Contains({5, 0, -3.1}));
  // Rays through shared edges and vertices of the quads' diagonals count once.
  EXPECT_TRUE(inside.Contains({5, 0.0, 0.0}));
  EXPECT_EQ(inside.Crossings({5, 0, 0}, 0), 1);
  EXPECT_EQ(inside.Crossings({3, 0, 0}, 0), 2);
}

TEST(MeshIo, YcbMeshesAreClosedEnough) {
  SQ_REQUIRE_SHARED_DATA();
  auto mesh = ReadMesh(test::SharedDataDir() + "/ycb/YcbMustardBottle/textured_simple_reoriented.obj");
  ASSERT_TRUE(mesh.ok()) << mesh.status().message();
  EXPECT_GT(mesh->triangles.size(), 10000u);
  const MeshMassProperties m = ComputeMassProperties(*mesh);
  // 0.096 x 0.058 x 0.192 m bounding box: the bottle fills a good part of it.
  EXPECT_GT(m.volume, 0.3 * 0.096 * 0.058 * 0.192);
  EXPECT_LT(m.volume, 0.096 * 0.058 * 0.192);
  MeshInsideTest inside(*mesh);
  EXPECT_TRUE(inside.Contains(m.centroid));
  EXPECT_FALSE(inside.Contains(m.centroid + Eigen::Vector3d(0.1, 0, 0)));
}

}  // namespace
}  // namespace sq::eval_mesh_test
