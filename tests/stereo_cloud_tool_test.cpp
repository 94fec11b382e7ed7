// End-to-end runs of the built stereo-cloud: the synthetic pair to a PCD, bad inputs (exit 3, the
// file named, no output file), bad usage (exit 2), and the calibration and evaluation modes.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "sq/io/cloud_io.h"
#include "sq/stereo/stereo_image.h"
#include "test_support.h"

namespace sq::stereo_cloud_tool_test {
namespace {

using Eigen::Vector3d;

// A scratch folder with the synthetic pair (left.png right.png mask.png calib.yaml).
const std::string& SyntheticDir() {
  static const std::string dir = [] {
    const std::string d = test::ScratchDir();
    const test::RunResult r = test::Run(test::ToolPath("stereo-cloud") + " --make-synthetic " + d);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return d;
  }();
  return dir;
}

TEST(StereoCloudTool, SyntheticPairToOrganizedPcd) {
  const std::string d = SyntheticDir();
  const std::string out = test::ScratchDir() + "/scene.pcd";
  const test::RunResult r = test::Run(test::ToolPath("stereo-cloud") + " --calib " + d + "/calib.yaml --min-depth 0.4 " + d +
                                "/left.png " + d + "/right.png -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("points with depth (640x480, frame left_camera_optical)"), std::string::npos) << r.err;
  CloudReadOptions keep;
  keep.keep_non_finite = true;
  Expected<CloudReadResult> cloud = ReadCloud(out, keep);
  ASSERT_TRUE(cloud.ok()) << cloud.status().message();
  EXPECT_EQ(cloud->cloud.width, 640u);
  EXPECT_EQ(cloud->cloud.height, 480u);
  EXPECT_TRUE(cloud->cloud.has_rgb());
  // The image centre sees the object's front at 0.5-0.62 m.
  const Vector3d centre = cloud->cloud.points[240 * 640 + 320];
  EXPECT_GT(centre.z(), 0.5);
  EXPECT_LT(centre.z(), 0.62);
  EXPECT_NEAR(centre.x(), 0.0, 0.01);

  // Same bytes on stdout; the mask keeps only the object.
  const test::RunResult piped = test::Run(test::ToolPath("stereo-cloud") + " -q --calib " + d + "/calib.yaml --min-depth 0.4 " +
                                    d + "/left.png " + d + "/right.png --mask " + d + "/mask.png -o - > " + out + ".m");
  ASSERT_EQ(piped.exit_code, 0) << piped.err;
  EXPECT_TRUE(piped.err.empty()) << piped.err;
  Expected<CloudReadResult> masked = ReadCloud(out + ".m");  // NaN dropped
  ASSERT_TRUE(masked.ok()) << masked.status().message();
  EXPECT_GT(masked->cloud.size(), 8000u);
  EXPECT_LT(masked->cloud.size(), 11000u);
}

TEST(StereoCloudTool, ExtrinsicsMoveTheCloud) {
  const std::string d = SyntheticDir();
  const std::string s = test::ScratchDir();
  test::WriteText(s + "/e.txt", "1 0 0 1.0\n0 1 0 0\n0 0 1 0\n");
  const test::RunResult r = test::Run(test::ToolPath("stereo-cloud") + " --calib " + d + "/calib.yaml --extrinsics " + s +
                                "/e.txt --frame shifted --roi 300,220,40,40 " + d + "/left.png " + d +
                                "/right.png -o " + s + "/c.pcd");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("frame shifted"), std::string::npos);
  Expected<CloudReadResult> c = ReadCloud(s + "/c.pcd");
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c->cloud.size(), 1600u);  // the 40x40 region of interest, all on the object
  EXPECT_NEAR(Centroid(c->cloud).x(), 1.0, 0.02);
  // The VIEWPOINT is the left camera's centre in the output frame, and sq-fit takes it (auto).
  ASSERT_TRUE(c->cloud.sensor_origin.has_value());
  EXPECT_LT((*c->cloud.sensor_origin - Vector3d(1.0, 0, 0)).norm(), 1e-12);
  const test::RunResult f = test::Run(test::ToolPath("sq-fit") + " -q " + s + "/c.pcd");
  ASSERT_EQ(f.exit_code, 0) << f.err;
  const auto fit = nlohmann::json::parse(f.out);
  ASSERT_TRUE(fit["fit"].contains("viewpoint")) << f.out;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(fit["fit"]["viewpoint"][i].get<double>(), i == 0 ? 1.0 : 0.0, 1e-9);
  // In the camera's own frame the camera is the origin: VIEWPOINT 0 0 0.
  const test::RunResult o = test::Run(test::ToolPath("stereo-cloud") + " -q --calib " + d +
                                      "/calib.yaml --roi 300,220,40,40 " + d + "/left.png " + d + "/right.png -o " + s +
                                      "/o.pcd");
  ASSERT_EQ(o.exit_code, 0) << o.err;
  Expected<CloudReadResult> oc = ReadCloud(s + "/o.pcd");
  ASSERT_TRUE(oc.ok() && oc->cloud.sensor_origin.has_value());
  EXPECT_EQ(oc->cloud.sensor_origin->norm(), 0.0);
}

TEST(StereoCloudTool, BadInputsExitThreeWithoutOutput) {
  const std::string d = SyntheticDir();
  const std::string s = test::ScratchDir();
  const std::string tool = test::ToolPath("stereo-cloud");
  const std::string out = s + "/never.pcd";
  struct Case {
    std::string args, expected;
  };
  Image small{320, 240, 3, std::vector<std::uint8_t>(320 * 240 * 3, 128)};
  ASSERT_TRUE(WriteImagePng(small, s + "/small.png").ok());
  test::WriteText(s + "/no_t.yaml", "%YAML:1.0\nM1: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 500., 0., "
                                    "320., 0., 500., 240., 0., 0., 1. ]\nD1: [ 0., 0., 0., 0., 0. ]\n");
  test::WriteText(s + "/notimage.png", "hello");
  const std::vector<Case> cases = {
      {"--calib " + d + "/calib.yaml " + s + "/missing.png " + d + "/right.png", s + "/missing.png"},
      {"--calib " + d + "/calib.yaml " + d + "/left.png " + s + "/notimage.png", s + "/notimage.png: not an image"},
      {"--calib " + d + "/calib.yaml " + d + "/left.png " + s + "/small.png", s + "/small.png: the right image is 320x240"},
      {"--calib " + s + "/no_t.yaml " + d + "/left.png " + d + "/right.png", "missing field 'M2'"},
      {"--calib " + d + "/calib.yaml --mask " + s + "/small.png " + d + "/left.png " + d + "/right.png",
       s + "/small.png: the mask is 320x240"},
      {"--calibrate " + d + "/left.png " + d + "/left.png " + d + "/left.png " + d + "/right.png " + d + "/right.png " + d +
           "/right.png",
       d + "/left.png: chessboard with 9x6 inner corners not found"},
  };
  for (const Case& c : cases) {
    const test::RunResult r = test::Run(tool + " " + c.args + " -o " + out);
    EXPECT_EQ(r.exit_code, 3) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
    EXPECT_FALSE(test::FileExists(out)) << c.args;
  }
}

TEST(StereoCloudTool, UsageAndHelp) {
  const std::string tool = test::ToolPath("stereo-cloud");
  const test::RunResult help = test::Run(tool + " --help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* option : {"--calib", "--extrinsics", "--mask", "--roi", "--min-depth", "--max-depth",
                             "--num-disparities", "--block-size", "--calibrate", "--evaluate", "--make-synthetic"})
    EXPECT_NE(help.out.find(option), std::string::npos) << option;
  for (const char* args : {"--no-such-flag", "--calib c.yaml --block-size 4 a.png b.png"})
    EXPECT_EQ(test::Run(tool + " " + args).exit_code, 2) << args;
}

TEST(StereoCloudTool, EvaluateMiddleburyJson) {
  SQ_REQUIRE_SHARED_DATA();
  const std::string out = test::ScratchDir() + "/eval.json";
  const test::RunResult r = test::Run(test::ToolPath("stereo-cloud") + " --evaluate " + test::SharedDataDir() +
                                "/middlebury/MiddEval3-trainingQ/ArtL -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(test::ReadText(out));
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["pair"], "ArtL");
  EXPECT_GE(j[0]["within_2px_share"].get<double>(), 0.85);
  EXPECT_LE(j[0]["median_relative_depth_error"].get<double>(), 0.004);
}

}  // namespace
}  // namespace sq::stereo_cloud_tool_test
