// sq-fit end to end: exit codes, the JSON document, the mesh, bad inputs (exit 3, no output file),
// and the real reference clouds in ../shared/data (skipped when absent).
#include <cmath>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sq/eval/synthetic_view.h"
#include "sq/fit/fit.h"
#include "sq/io/cloud_io.h"
#include "test_support.h"

namespace sq::sq_fit_tool_test {
namespace {

using test::FileExists;
using test::ReadText;
using RunCommand = decltype(&test::Run);
const RunCommand Shell = &test::Run;
using test::ScratchDir;
using test::SharedDataDir;
using test::ToolPath;
using test::WriteText;

std::string Quote(const std::string& s) { return "'" + s + "'"; }

// A partial view of a 6 x 4 x 3 cm rounded box, written as PCD.
std::string WriteSyntheticCloud(const std::string& dir) {
  Superquadric truth;
  truth.size = Vector3d(0.06, 0.04, 0.03);
  truth.epsilon = Eigen::Vector2d(0.5, 0.5);
  truth.rotation = RotationFromRpy(Vector3d(0.3, 0.2, -0.6));
  PartialViewOptions v;
  v.camera_position = Vector3d(0.1, -0.2, -0.35);
  v.num_points = 800;
  const std::string path = dir + "/view.pcd";
  EXPECT_TRUE(WriteCloud(MakePartialView(truth, v).cloud, path).ok());
  return path;
}

TEST(SqFitTool, WritesTheFittedModelAndMesh) {
  const std::string dir = ScratchDir();
  const std::string cloud = WriteSyntheticCloud(dir);
  const auto r = Shell(Quote(ToolPath("sq-fit")) + " " + Quote(cloud) + " -o " + Quote(dir + "/m.json") + " --mesh " +
                     Quote(dir + "/m.ply"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(ReadText(dir + "/m.json"));
  for (const char* k : {"size", "epsilon", "center", "rotation", "quaternion_xyzw", "rpy"})
    EXPECT_TRUE(j["superquadric"].contains(k)) << k;
  for (const char* k : {"solver", "status", "cost", "iterations", "time_ms", "points_in", "points_used"})
    EXPECT_TRUE(j["fit"].contains(k)) << k;
  EXPECT_EQ(j["fit"]["points_in"], 800);
  EXPECT_NEAR(j["superquadric"]["size"][0].get<double>() * j["superquadric"]["size"][1].get<double>() *
                  j["superquadric"]["size"][2].get<double>(),
              0.06 * 0.04 * 0.03, 0.1 * 0.06 * 0.04 * 0.03);
  EXPECT_EQ(ReadText(dir + "/m.ply").rfind("ply", 0), 0u);
}

TEST(SqFitTool, ReadsStdinAndWritesStdoutWithIpopt) {
  const std::string dir = ScratchDir();
  const std::string cloud = WriteSyntheticCloud(dir);
  const auto r = Shell(Quote(ToolPath("sq-fit")) + " --solver ipopt -q < " + Quote(cloud));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["fit"]["solver"], "ipopt");
  EXPECT_TRUE(r.err.empty()) << r.err;  // quiet, and no Ipopt banner anywhere
  EXPECT_EQ(r.out.find("Ipopt"), std::string::npos);
}

TEST(SqFitTool, RobustRecordsTheMixtureInTheFitBlock) {
  const std::string dir = ScratchDir();
  const std::string cloud = WriteSyntheticCloud(dir);
  const auto r = Shell(Quote(ToolPath("sq-fit")) + " --robust -q " + Quote(cloud));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["fit"]["outlier_model"], "mixture");
  // A clean view: nearly every point is a surface point, and sigma is far below a millimetre.
  EXPECT_GT(j["fit"]["inlier_weight_share"].get<double>(), 0.9);
  EXPECT_LT(j["fit"]["mixture_sigma_m"].get<double>(), 0.0005);
  EXPECT_LE(j["fit"]["inlier_weight_count"].get<int>(), j["fit"]["points_used"].get<int>());
}

TEST(SqFitTool, BadFlagIsAUsageError) {
  EXPECT_EQ(Shell(Quote(ToolPath("sq-fit")) + " --no-such-flag x.pcd").exit_code, 2);
  EXPECT_EQ(Shell(Quote(ToolPath("sq-fit")) + " --cost volume x.pcd").exit_code, 2);
  const auto help = Shell(Quote(ToolPath("sq-fit")) + " --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("--solver"), std::string::npos);
}

TEST(SqFitTool, BadInputsExitThreeNamingTheFileAndWriteNothing) {
  const std::string dir = ScratchDir();
  std::string line, plane, few, equal;
  for (int i = 0; i < 40; ++i) {
    line += std::to_string(0.01 * i) + " " + std::to_string(0.02 * i) + " 0.5\n";
    plane += std::to_string(0.01 * (i % 6)) + " " + std::to_string(0.01 * (i / 6)) + " 0.5\n";
    equal += "0.1 0.2 0.3\n";
  }
  for (int i = 0; i < 8; ++i) few += std::to_string(0.01 * i) + " " + std::to_string(0.03 * (i % 3)) + " " +
                                     std::to_string(0.02 * (i % 2)) + "\n";
  const struct {
    const char* name;
    std::string text;
  } inputs[] = {{"empty.txt", ""},
                {"few.txt", few},
                {"equal.txt", equal},
                {"line.txt", line},
                {"plane.txt", plane},
                {"columns.txt", "0.1 0.2\n0.3 0.4\n"},
                {"truncated.pcd", "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                                  "WIDTH 100\nHEIGHT 1\nPOINTS 100\nDATA binary\nabc"}};
  for (const auto& in : inputs) {
    const std::string path = dir + "/" + in.name;
    WriteText(path, in.text);
    const std::string out = dir + "/out_" + std::string(in.name) + ".json";
    const auto r = Shell(Quote(ToolPath("sq-fit")) + " " + Quote(path) + " -o " + Quote(out));
    EXPECT_EQ(r.exit_code, 3) << in.name << ": " << r.err;
    EXPECT_NE(r.err.find(in.name), std::string::npos) << r.err;
    EXPECT_FALSE(FileExists(out)) << in.name;
  }
  const auto missing = Shell(Quote(ToolPath("sq-fit")) + " " + Quote(dir + "/nope.pcd"));
  EXPECT_EQ(missing.exit_code, 3);
}

// A flat box on the table z = 0 seen from 60 degrees above: with --plane or --table the model's
// lowest point stays on the table; a plane with a zero normal is bad input naming its file.
TEST(SqFitTool, SupportPlaneFromTableFileOrFlag) {
  const std::string dir = ScratchDir();
  Superquadric truth;
  truth.size = Vector3d(0.045, 0.03, 0.02);
  truth.epsilon = Eigen::Vector2d(0.1, 0.1);
  truth.center = Vector3d(0.0, 0.0, 0.02);
  PartialViewOptions v;
  v.camera_position = truth.center + 0.4 * Vector3d(-0.5, 0.0, std::sqrt(0.75));
  v.num_points = 1000;
  v.noise_sigma_m = 0.001;
  const std::string cloud = dir + "/table_view.pcd";
  ASSERT_TRUE(WriteCloud(MakePartialView(truth, v).cloud, cloud).ok());
  WriteText(dir + "/table.json", "{\"plane\": [0, 0, 2, 0]}\n");  // normalised on reading
  for (const std::string& flag : {std::string("--plane 0,0,1,0"), "--table " + Quote(dir + "/table.json")}) {
    const auto r = Shell(Quote(ToolPath("sq-fit")) + " -q " + flag + " " + Quote(cloud));
    ASSERT_EQ(r.exit_code, 0) << flag << ": " << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_NEAR(j["fit"]["lowest_point_height_m"].get<double>(), 0.0, 0.002) << flag;
  }
  WriteText(dir + "/bad_table.json", "{\"plane\": [0, 0, 0, 0.1]}\n");
  const std::string out = dir + "/bad_table_out.json";
  const auto bad = Shell(Quote(ToolPath("sq-fit")) + " --table " + Quote(dir + "/bad_table.json") + " " + Quote(cloud) +
                         " -o " + Quote(out));
  EXPECT_EQ(bad.exit_code, 3) << bad.err;
  EXPECT_NE(bad.err.find("bad_table.json"), std::string::npos) << bad.err;
  EXPECT_FALSE(FileExists(out));
  const auto bad_flag = Shell(Quote(ToolPath("sq-fit")) + " --plane 0,0,0,1 " + Quote(cloud));
  EXPECT_EQ(bad_flag.exit_code, 3) << bad_flag.err;
  EXPECT_NE(bad_flag.err.find("--plane"), std::string::npos) << bad_flag.err;
}

// --- Real reference clouds (../shared/data). Sizes are full extents in metres.

nlohmann::json FitShared(const std::string& relative, const std::string& extra = "") {
  const auto r = Shell(Quote(ToolPath("sq-fit")) + " -q " + extra + " " + Quote(SharedDataDir() + "/" + relative));
  EXPECT_EQ(r.exit_code, 0) << relative << ": " << r.err;
  return r.exit_code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json();
}

// The full extent of the fitted solid along the world axis `axis` (sum over object axes of the
// projected semi-axes, exact for boxes, an upper bound otherwise).
double ExtentAlong(const nlohmann::json& sq, int axis) {
  double e = 0.0;
  for (int k = 0; k < 3; ++k) e += 2.0 * sq["size"][k].get<double>() * std::abs(sq["rotation"][axis][k].get<double>());
  return e;
}

TEST(SqFitTool, RealBottleHasABottleHeight) {
  SQ_REQUIRE_SHARED_DATA();
  const nlohmann::json j = FitShared("superquadric-lib/example-bottle");
  ASSERT_FALSE(j.is_null());
  // iCub root frame, z up: the bottle stands about 0.15-0.25 m tall and is 5-10 cm wide.
  const auto& s = j["superquadric"];
  const double height = ExtentAlong(s, 2);
  EXPECT_GT(height, 0.14);
  EXPECT_LT(height, 0.26);
  double largest = 0, smallest = 1;
  for (int k = 0; k < 3; ++k) {
    largest = std::max(largest, s["size"][k].get<double>());
    smallest = std::min(smallest, s["size"][k].get<double>());
  }
  EXPECT_GT(smallest, 0.015);
  EXPECT_LT(largest, 0.13);
}

TEST(SqFitTool, RealMilkCartonIsABox) {
  SQ_REQUIRE_SHARED_DATA();
  const nlohmann::json j = FitShared("pcl/milk.pcd");
  ASSERT_FALSE(j.is_null());
  const auto& s = j["superquadric"];
  EXPECT_LT(s["epsilon"][0].get<double>(), 0.5);
  EXPECT_LT(s["epsilon"][1].get<double>(), 0.5);
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(s["size"][k].get<double>(), 0.02);
    EXPECT_LT(s["size"][k].get<double>(), 0.15);
  }
}

TEST(SqFitTool, RealFindSuperquadricCloudsFitPlausibly) {
  SQ_REQUIRE_SHARED_DATA();
  for (const char* name : {"box", "car", "cleanser", "cylinder", "toy"}) {
    const nlohmann::json j = FitShared(std::string("find-superquadric/") + name + ".txt");
    ASSERT_FALSE(j.is_null()) << name;
    // Table-top objects a hand can grasp: every semi-axis between 1 and 15 cm.
    for (int k = 0; k < 3; ++k) {
      EXPECT_GT(j["superquadric"]["size"][k].get<double>(), 0.01) << name;
      EXPECT_LT(j["superquadric"]["size"][k].get<double>(), 0.15) << name;
    }
    // Most points near the surface, except for the toy, which is not convex (no single
    // superquadric fits it).
    if (std::string(name) != "toy") EXPECT_GT(j["fit"]["inlier_share"].get<double>(), 0.5) << name;
  }
}

}  // namespace
}  // namespace sq::sq_fit_tool_test
