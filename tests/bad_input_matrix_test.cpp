// The bad-input matrix (issue 7): every tool on hostile or degenerate input must end with a clear
// message naming the file, the documented exit code, no output file (and no temporary left
// behind), and no crash; pipeline faults (a closed or full output, an input cut short) likewise.
#include <dirent.h>

#include <algorithm>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sq/cloud_io.h"
#include "sq/json_io.h"
#include "sq/synthetic_view.h"
#include "test_support.h"

namespace sq {
namespace {

using test::ToolPath;

std::vector<std::string> Entries(const std::string& dir) {
  std::vector<std::string> names;
  if (DIR* d = opendir(dir.c_str())) {
    while (dirent* e = readdir(d))
      if (std::string(e->d_name) != "." && std::string(e->d_name) != "..") names.push_back(e->d_name);
    closedir(d);
  }
  return names;
}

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
  const std::string robot = std::string(SQ_SOURCE_DIR) + "/robot/icub.yaml";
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

TEST_F(BadInputMatrix, PipelineFaultsEndNonZeroWithoutTruncatedFiles) {
  const std::string fit = ToolPath("sq-fit") + " -q ";
  // Output that cannot be written: a full disk, a closed stdout, a pipe closed early.
  auto full = test::Run(fit + dir_ + "/good.pcd > /dev/full");
  EXPECT_EQ(full.exit_code, 5) << full.err;
  EXPECT_NE(full.err.find("stdout"), std::string::npos) << full.err;
  auto closed = test::Run(fit + dir_ + "/good.pcd >&-");
  EXPECT_EQ(closed.exit_code, 5) << closed.err;
  // A reader that has gone before the tool writes (the fit takes tens of milliseconds; `true`
  // exits at once): the write fails with EPIPE, the tool says so and exits 5.
  auto piped = test::Run("bash -c '" + fit + dir_ + "/good.pcd --mesh " + dir_ + "/m.ply | true; echo status=${PIPESTATUS[0]}'");
  EXPECT_NE(piped.out.find("status=5"), std::string::npos) << piped.out << piped.err;
  // An input pipe that ends early: a truncated cloud, exit 3, nothing written.
  const auto before = Entries(dir_).size();
  auto cut = test::Run("head -c 300 " + dir_ + "/good.pcd | " + fit + "- -o " + dir_ + "/cut.json");
  EXPECT_EQ(cut.exit_code, 3) << cut.err;
  EXPECT_NE(cut.err.find("stdin"), std::string::npos) << cut.err;
  EXPECT_EQ(Entries(dir_).size(), before) << "the cut-short run must write nothing";
}

}  // namespace
}  // namespace sq
