// The bad-input matrix: every tool on hostile or degenerate input must end with a clear
// message naming the file, the documented exit code, no output file (and no temporary left
// behind), and no crash; pipeline faults (a closed or full output, an input cut short) likewise.
#include <dirent.h>

#include <algorithm>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sq/eval/synthetic_view.h"
#include "sq/io/cloud_io.h"
#include "sq/io/json_io.h"
#include "test_support.h"

namespace sq::bad_input_matrix_test {
namespace {

using test::Entries;
using test::ToolPath;

class BadInputMatrix : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::ScratchDir();
    // A valid single view for the cases that need one.
    Superquadric box;
    box.size = Vector3d(0.03, 0.04, 0.05);
    box.epsilon = Eigen::Vector2d(0.3, 0.3);
    box.center = Vector3d(0.0, 0.0, 0.4);
    PartialViewOptions o;
    o.camera_position = Vector3d(0.1, -0.1, 0.0);
    o.num_points = 600;
    good_ = MakePartialView(box, o).cloud;
    ASSERT_TRUE(WriteCloud(good_, dir_ + "/good.pcd").ok());
  }

  std::string Write(const std::string& name, const std::string& text) {
    test::WriteText(dir_ + "/" + name, text);
    return dir_ + "/" + name;
  }
  std::string WriteCloudFile(const std::string& name, const std::vector<Vector3d>& points) {
    PointCloud c;
    c.points = points;
    c.width = static_cast<std::uint32_t>(points.size());
    EXPECT_TRUE(WriteCloud(c, dir_ + "/" + name, CloudFormat::kText).ok());
    return dir_ + "/" + name;
  }

  // Runs `command` (which writes to dir_/out.*), expects `code`, a message naming `file`, and no
  // file in dir_ other than the inputs.
  void ExpectRejected(const std::string& command, int code, const std::string& file) {
    const auto before = Entries(dir_);
    const auto r = test::Run(command);
    EXPECT_EQ(r.exit_code, code) << command << "\nstderr: " << r.err;
    EXPECT_LT(r.exit_code, 128) << "crashed: " << command;
    EXPECT_NE(r.err.find(file.substr(file.rfind('/') + 1)), std::string::npos)
        << "the message must name " << file << ": " << r.err;
    EXPECT_EQ(Entries(dir_).size(), before.size()) << "left a file behind: " << command;
  }

  std::string dir_;
  PointCloud good_;
};

TEST_F(BadInputMatrix, SqFitRejectsUnusableClouds) {
  const std::string fit = ToolPath("sq-fit") + " -q ";
  const std::string out = " -o " + dir_ + "/out.json";
  ExpectRejected(fit + Write("empty.pcd", "") + out, 3, "empty.pcd");
  // A header that lies about the point count (ascii data holds 2 of 100 points).
  ExpectRejected(fit +
                     Write("lying.pcd",
                           "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 100\nHEIGHT 1\n"
                           "POINTS 100\nDATA ascii\n1 2 3\n4 5 6\n") +
                     out,
                 3, "lying.pcd");
  // A binary file cut short.
  const std::string bytes = test::ReadText(dir_ + "/good.pcd");
  ExpectRejected(fit + Write("truncated.pcd", bytes.substr(0, bytes.size() / 2)) + out, 3, "truncated.pcd");
  ExpectRejected(fit + Write("nan.txt", "nan nan nan\ninf 0 1\n1 -inf 2\n") + out, 3, "nan.txt");
  ExpectRejected(fit + Write("single.txt", "0.1 0.2 0.3\n") + out, 3, "single.txt");
  ExpectRejected(fit + WriteCloudFile("same.txt", std::vector<Vector3d>(200, Vector3d(0.1, 0.2, 0.3))) + out, 3,
                 "same.txt");
  std::vector<Vector3d> line, plane;
  for (int i = 0; i < 200; ++i) {
    line.emplace_back(0.001 * i, 0.002 * i, 0.5);
    plane.emplace_back(0.001 * (i % 20), 0.001 * (i / 20), 0.5);
  }
  ExpectRejected(fit + WriteCloudFile("line.txt", line) + out, 3, "line.txt");
  ExpectRejected(fit + WriteCloudFile("plane.txt", plane) + out, 3, "plane.txt");
  ExpectRejected(fit + Write("columns.txt", "1 2 3\n4 5\n") + out, 3, "columns.txt");
  ExpectRejected(fit + Write("doc.json", "{\"plane\": [0, 0, 1, 0]}") + out, 3, "doc.json");
}

TEST_F(BadInputMatrix, SqFitTakesACloudInMillimetres) {
  PointCloud mm = good_;
  for (auto& p : mm.points) p *= 1000.0;
  ASSERT_TRUE(WriteCloud(mm, dir_ + "/mm.pcd").ok());
  const auto r = test::Run(ToolPath("sq-fit") + " -q " + dir_ + "/mm.pcd");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto doc = ParseJson(r.out, "stdout");
  ASSERT_TRUE(doc.ok());
  auto s = SuperquadricFromJson(doc->at("superquadric"), "out");
  ASSERT_TRUE(s.ok()) << s.status().message();
  // The same box, in millimetres: sorted semi-axes 30, 40, 50 within 3 mm.
  std::vector<double> a = {s->size[0], s->size[1], s->size[2]};
  std::sort(a.begin(), a.end());
  EXPECT_NEAR(a[0], 30.0, 3.0);
  EXPECT_NEAR(a[1], 40.0, 3.0);
  EXPECT_NEAR(a[2], 50.0, 3.0);
}

TEST_F(BadInputMatrix, SqFilterRejectsUnusableClouds) {
  const std::string filter = ToolPath("sq-filter") + " -q ";
  const std::string out = " -o " + dir_ + "/out.pcd";
  ExpectRejected(filter + Write("empty.pcd", "") + out, 3, "empty.pcd");
  ExpectRejected(filter + Write("nan.txt", "nan nan nan\nnan 0 1\n") + out, 3, "nan.txt");
  const std::string bytes = test::ReadText(dir_ + "/good.pcd");
  ExpectRejected(filter + Write("truncated.pcd", bytes.substr(0, bytes.size() / 3)) + out, 3, "truncated.pcd");
}

TEST_F(BadInputMatrix, SqGraspRejectsBadModelsRobotsAndPlanes) {
  const std::string robot = test::IcubYamlPath();
  const std::string grasp = ToolPath("sq-grasp") + " -q --robot ";
  const std::string out = " -o " + dir_ + "/out.json";
  Superquadric model;
  model.size = Vector3d(0.03, 0.03, 0.05);
  model.center = Vector3d(-0.3, 0.0, -0.14);
  nlohmann::json doc = {{"superquadric", SuperquadricToJson(model)}};
  nlohmann::json negative = doc;
  negative["superquadric"]["size"][0] = -0.03;
  ExpectRejected(grasp + robot + " --plane 0,0,1,0.19 " + Write("negative.json", negative.dump()) + out, 3, "negative.json");
  nlohmann::json exponent = doc;
  exponent["superquadric"]["epsilon"] = {0.5, 2.5};
  ExpectRejected(grasp + robot + " --plane 0,0,1,0.19 " + Write("exponent.json", exponent.dump()) + out, 3, "exponent.json");
  const std::string fit = Write("fit.json", doc.dump());
  ExpectRejected(grasp + robot + " --table " + Write("zero.json", "{\"plane\": [0, 0, 0, 1]}") + " " + fit + out, 3,
                 "zero.json");
  // The robot file with a field removed.
  std::string yaml = test::ReadText(robot);
  const std::size_t at = yaml.find("palm_normal:");
  ASSERT_NE(at, std::string::npos);
  yaml.erase(at, yaml.find('\n', at) - at);
  ExpectRejected(grasp + Write("robot.yaml", yaml) + " --plane 0,0,1,0.19 " + fit + out, 3, "robot.yaml");
}

TEST_F(BadInputMatrix, StereoCloudRejectsMissingImagesAndCalibrations) {
  const std::string stereo = ToolPath("stereo-cloud") + " -q ";
  const std::string out = " -o " + dir_ + "/out.pcd";
  const std::string calib = Write("calib.txt", "cam0=[500 0 320; 0 500 240; 0 0 1]\ndoffs=0\nbaseline=100\n");
  ExpectRejected(stereo + "--calib " + calib + " " + dir_ + "/left.png " + dir_ + "/right.png" + out, 3, "calib.txt");
}

TEST_F(BadInputMatrix, SqFitRejectsZeroNormalPlanesAndInfiniteNumbers) {
  const std::string fit = ToolPath("sq-fit") + " -q ";
  const std::string out = " -o " + dir_ + "/out.json";
  const std::string good = dir_ + "/good.pcd";
  ExpectRejected(fit + "--plane 0,0,0,1 " + good + out, 3, "--plane");
  ExpectRejected(fit + "--table " + Write("zero.json", "{\"plane\": [0, 0, 0, 1]}") + " " + good + out, 3, "zero.json");
  ExpectRejected(fit + "--table " + Write("huge.json", "{\"plane\": [0, 0, 1e999, 1]}") + " " + good + out, 3,
                 "huge.json");
  // 1e999 overflows to inf: every point is non-finite, nothing is left to fit.
  ExpectRejected(fit + Write("overflow.txt", "1e999 0 0\n0 1e999 0\n0 0 -1e999\n") + out, 3, "overflow.txt");
}

// A header may claim any number of points; beyond CloudReadOptions::max_points (sq/io/cloud_io.h)
// the reader refuses at once, before allocating anything.
TEST_F(BadInputMatrix, CloudsAboveThePointLimitAreRefusedBeforeAllocating) {
  const std::string fit = ToolPath("sq-fit") + " -q ";
  const std::string filter = ToolPath("sq-filter") + " -q ";
  const std::string pcd = Write("huge.pcd",
                                "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 4000000000\n"
                                "HEIGHT 1\nPOINTS 4000000000\nDATA binary\n" + std::string(120, '\0'));
  const std::string ply = Write("huge.ply",
                                "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
                                "property float y\nproperty float z\nend_header\n" + std::string(120, '\0'));
  ExpectRejected(fit + pcd + " -o " + dir_ + "/out.json", 3, "huge.pcd");
  ExpectRejected(fit + ply + " -o " + dir_ + "/out.json", 3, "huge.ply");
  ExpectRejected(filter + pcd + " -o " + dir_ + "/out.pcd", 3, "huge.pcd");
  ExpectRejected(filter + ply + " -o " + dir_ + "/out.pcd", 3, "huge.ply");
}

TEST_F(BadInputMatrix, SqFilterOnDegenerateClouds) {
  const std::string filter = ToolPath("sq-filter") + " -q ";
  const std::string out = " -o " + dir_ + "/out.pcd";
  ExpectRejected(filter +
                     Write("lying.pcd",
                           "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 100\nHEIGHT 1\n"
                           "POINTS 100\nDATA ascii\n1 2 3\n4 5 6\n") +
                     out,
                 3, "lying.pcd");
  // A single point and 200 copies of one point (one voxel) leave fewer than 3 points for RANSAC:
  // exit 4 when the plane is required; by default (no table found, go on) the density step
  // removes the lone point (exit 3).
  ExpectRejected(filter + "--plane required " + Write("single.txt", "0.1 0.2 0.3\n") + out, 4, "single.txt");
  ExpectRejected(filter + Write("single.txt", "0.1 0.2 0.3\n") + out, 3, "single.txt");
  ExpectRejected(filter + "--plane required " +
                     WriteCloudFile("same.txt", std::vector<Vector3d>(200, Vector3d(0.1, 0.2, 0.3))) + out,
                 4, "same.txt");
  ExpectRejected(filter + Write("columns.txt", "1 2 3\n4 5\n") + out, 3, "columns.txt");
  // A bare 0.6 m plane is a table, removed with every point (exit 3); a 10 cm patch is no table
  // (an object's face), which --plane required refuses (exit 4); a line holds no plane (exit 4).
  std::vector<Vector3d> line, plane, patch;
  for (int i = 0; i < 400; ++i) {
    line.emplace_back(0.0005 * i, 0.001 * i, 0.5);
    patch.emplace_back(0.005 * (i % 20), 0.005 * (i / 20), 0.5);
  }
  for (int i = 0; i < 1600; ++i) plane.emplace_back(0.015 * (i % 40), 0.015 * (i / 40), 0.5);
  ExpectRejected(filter + WriteCloudFile("plane.txt", plane) + out, 3, "plane.txt");
  ExpectRejected(filter + "--plane required " + WriteCloudFile("patch.txt", patch) + out, 4, "patch.txt");
  ExpectRejected(filter + "--plane required " + WriteCloudFile("line.txt", line) + out, 4, "line.txt");
}

TEST_F(BadInputMatrix, SqFilterKeepsACloudInMillimetresWhole) {
  // sq-filter's defaults are in metres (voxel 2 mm, cluster tolerance ...): a cloud in millimetres
  // is one point per voxel and one cluster per point; with --voxel 0 --plane off --no-cluster
  // every point comes through unchanged.
  PointCloud mm = good_;
  for (auto& p : mm.points) p *= 1000.0;
  ASSERT_TRUE(WriteCloud(mm, dir_ + "/mm.pcd").ok());
  const auto r = test::Run(ToolPath("sq-filter") + " -q --voxel 0 --plane off --density-min 0 --outlier-k 0 "
                           "--no-cluster " + dir_ + "/mm.pcd -o " + dir_ + "/mm_out.pcd");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto back = ReadCloud(dir_ + "/mm_out.pcd");
  ASSERT_TRUE(back.ok()) << back.status().message();
  ASSERT_EQ(back->cloud.size(), mm.size());
  EXPECT_NEAR((back->cloud.points[7] - mm.points[7]).norm(), 0.0, 1e-3);
}

TEST_F(BadInputMatrix, SqGraspRejectsBrokenDocuments) {
  const std::string robot = test::IcubYamlPath();
  const std::string grasp = ToolPath("sq-grasp") + " -q --robot " + robot + " --plane 0,0,1,0.19 ";
  const std::string out = " -o " + dir_ + "/out.json";
  Superquadric model;
  model.size = Vector3d(0.03, 0.03, 0.05);
  model.center = Vector3d(-0.3, 0.0, -0.14);
  const std::string doc = nlohmann::json{{"superquadric", SuperquadricToJson(model)}}.dump();
  ExpectRejected(grasp + Write("empty.json", "") + out, 3, "empty.json");
  ExpectRejected(grasp + Write("cut.json", doc.substr(0, doc.size() / 2)) + out, 3, "cut.json");
  std::string inf = doc;
  inf.replace(inf.find("0.03"), 4, "1e999");
  ExpectRejected(grasp + Write("inf.json", inf) + out, 3, "inf.json");
  ExpectRejected(grasp + Write("cloud.json", test::ReadText(dir_ + "/good.pcd")) + out, 3, "cloud.json");
  const std::string fit = Write("fit.json", doc);
  ExpectRejected(ToolPath("sq-grasp") + " -q --robot " + robot + " --plane 0,0,0,1 " + fit + out, 3, "--plane");
}

TEST_F(BadInputMatrix, SqGraspRejectsBrokenRobotFiles) {
  const std::string yaml = test::ReadText(test::IcubYamlPath());
  Superquadric model;
  model.size = Vector3d(0.03, 0.03, 0.05);
  model.center = Vector3d(-0.3, 0.0, -0.14);
  const std::string fit = Write("fit.json", nlohmann::json{{"superquadric", SuperquadricToJson(model)}}.dump());
  const auto run = [&](const std::string& name, const std::string& text) {
    ExpectRejected(ToolPath("sq-grasp") + " -q --robot " + Write(name, text) + " --plane 0,0,1,0.19 " + fit + " -o " +
                       dir_ + "/out.json",
                   3, name);
  };
  run("empty.yaml", "");
  run("cut.yaml", yaml.substr(0, yaml.size() / 2));
  run("syntax.yaml", "hands: [right: {\n");
  std::string nan = yaml;
  nan.replace(nan.find("size: [0.03"), 11, "size: [.nan");
  run("nan.yaml", nan);
  std::string negative = yaml;
  negative.replace(negative.find("size: [0.03"), 11, "size: [-0.03");
  run("negative.yaml", negative);
  std::string exponent = yaml;
  exponent.replace(exponent.find("epsilon: [1, 1]"), 15, "epsilon: [1, 2.5]");
  run("exponent.yaml", exponent);
  std::string no_joints = yaml;
  no_joints.replace(no_joints.find("joints:"), 7, "jonits:");
  run("joints.yaml", no_joints);
}

TEST_F(BadInputMatrix, SqEvalRejectsBadModelsAndMeshes) {
  const std::string eval = ToolPath("sq-eval") + " ";
  ASSERT_EQ(test::Run(eval + "scene --superquadric 0.03,0.04,0.05,0.5,0.5 --seed 1 -o " + dir_ + "/scene.pcd --truth " +
                      dir_ + "/truth.json")
                .exit_code,
            0);
  Superquadric model;
  model.size = Vector3d(0.03, 0.04, 0.05);
  nlohmann::json doc = {{"superquadric", SuperquadricToJson(model)}};
  const std::string truth = " --truth " + dir_ + "/truth.json";
  const std::string out = " -o " + dir_ + "/score.json";
  nlohmann::json negative = doc;
  negative["superquadric"]["size"][1] = -0.04;
  ExpectRejected(eval + "score" + truth + " --fit " + Write("negative.json", negative.dump()) + out, 3,
                 "negative.json");
  nlohmann::json exponent = doc;
  exponent["superquadric"]["epsilon"] = {0.0, 1.0};
  ExpectRejected(eval + "score" + truth + " --fit " + Write("exponent.json", exponent.dump()) + out, 3,
                 "exponent.json");
  ExpectRejected(eval + "score --truth " + Write("empty.json", "") + " --fit " + Write("fit.json", doc.dump()) + out, 3,
                 "empty.json");
  const std::string scene = " -o " + dir_ + "/m.pcd --truth " + dir_ + "/mt.json";
  ExpectRejected(eval + "scene --mesh " + Write("empty.ply", "") + scene, 3, "empty.ply");
  ExpectRejected(eval + "scene --mesh " +
                     Write("cut.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                      "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                      "end_header\n0 0 0\n1 0 0\n") +
                     scene,
                 3, "cut.ply");
  ExpectRejected(eval + "scene --mesh " +
                     Write("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n") + scene,
                 3, "nan.obj");
}

TEST_F(BadInputMatrix, StereoCloudRejectsEmptyAndTruncatedImages) {
  const std::string stereo = ToolPath("stereo-cloud") + " -q ";
  const auto made = test::Run(stereo + "--make-synthetic " + dir_ + "/pair");
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const std::string pair = dir_ + "/pair";
  const std::string calib = "--calib " + pair + "/calib.yaml ";
  const std::string out = " -o " + dir_ + "/out.pcd";
  const std::string png = test::ReadText(pair + "/right.png");
  ExpectRejected(stereo + calib + pair + "/left.png " + Write("empty.png", "") + out, 3, "empty.png");
  ExpectRejected(stereo + calib + pair + "/left.png " + Write("cut.png", png.substr(0, png.size() / 2)) + out, 3,
                 "cut.png");
  std::string yaml = test::ReadText(pair + "/calib.yaml");
  const std::size_t at = yaml.find("data: [");
  ASSERT_NE(at, std::string::npos);
  yaml.replace(at, 7, "data: [ .nan, ");
  ExpectRejected(stereo + "--calib " + Write("nan.yaml", yaml) + " " + pair + "/left.png " + pair + "/right.png" + out,
                 3, "nan.yaml");
}
}  // namespace
}  // namespace sq::bad_input_matrix_test
