// sq-eval render: the table, the chosen grasp only unless --all-grasps, and the view from the
// camera with the camera's up for camera-frame clouds.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sq/stereo/stereo_image.h"
#include "test_support.h"

namespace sq::render_tool_test {
namespace {

const std::string kEval = test::ToolPath("sq-eval");

Image Png(const std::string& path) {
  auto image = ReadImage(path);
  EXPECT_TRUE(image.ok()) << image.status().message();
  return image.ok() ? *image : Image{};
}

// Pixels that differ between two renders of the same size, within rows [row0, row1).
int Changed(const Image& a, const Image& b, int row0 = 0, int row1 = 1 << 30) {
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  int n = 0;
  for (int y = std::max(0, row0); y < std::min(a.height, row1); ++y)
    for (int x = 0; x < a.width; ++x) {
      const std::uint8_t *p = a.row(y) + 3 * x, *q = b.row(y) + 3 * x;
      if (std::abs(p[0] - q[0]) + std::abs(p[1] - q[1]) + std::abs(p[2] - q[2]) > 12) ++n;
    }
  return n;
}

class RenderTool : public ::testing::Test {
 protected:
  void SetUp() override {
    d_ = test::ScratchDir();
    const auto scene = test::Run(kEval + " scene --superquadric 0.03,0.04,0.06,0.2,0.6 --name box --seed 5 -o " + d_ +
                                 "/c.pcd --truth " + d_ + "/t.json --table " + d_ + "/table.json");
    ASSERT_EQ(scene.exit_code, 0) << scene.err;
    const auto truth = nlohmann::json::parse(test::ReadText(d_ + "/t.json"));
    test::WriteText(d_ + "/fit.json", nlohmann::json{{"superquadric", truth["truth"]["superquadric"]}}.dump());
    const auto grasp = test::Run(test::ToolPath("sq-grasp") + " -q --robot " + test::IcubYamlPath() + " --table " + d_ +
                                 "/table.json " + d_ + "/fit.json -o " + d_ + "/g.json");
    ASSERT_EQ(grasp.exit_code, 0) << grasp.err;
  }
  Image Render(const std::string& name, const std::string& args) {
    const auto r = test::Run(kEval + " render --no-legend --cloud " + d_ + "/c.pcd --fit " + d_ + "/fit.json " + args +
                             " -o " + d_ + "/" + name);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return Png(d_ + "/" + name);
  }
  std::string d_;
};

TEST_F(RenderTool, TableIsDrawnUnderTheObject) {
  const Image plain = Render("plain.png", "");
  const Image table = Render("table.png", "--table " + d_ + "/table.json");
  // The object is in the middle of the picture; the table shows below and around it.
  EXPECT_GT(Changed(plain, table, plain.height / 2), 5000);
  // A malformed table file is refused, naming it.
  test::WriteText(d_ + "/bad.json", "{\"plane\": [0, 0, 0]}");
  const auto bad = test::Run(kEval + " render --cloud " + d_ + "/c.pcd --table " + d_ + "/bad.json -o " + d_ + "/x.png");
  EXPECT_EQ(bad.exit_code, 3);
  EXPECT_NE(bad.err.find("bad.json"), std::string::npos) << bad.err;
  EXPECT_FALSE(test::FileExists(d_ + "/x.png"));
}

TEST_F(RenderTool, ChosenGraspOnlyUnlessAllGrasps) {
  const auto doc = nlohmann::json::parse(test::ReadText(d_ + "/g.json"));
  ASSERT_EQ(doc["grasps"].size(), 2u);
  ASSERT_TRUE(doc["grasps"][0]["feasible"].get<bool>() && doc["grasps"][1]["feasible"].get<bool>());
  const Image none = Render("none.png", "");
  const Image chosen = Render("chosen.png", "--grasp " + d_ + "/g.json");
  const Image all = Render("all.png", "--grasp " + d_ + "/g.json --all-grasps");
  const int chosen_px = Changed(none, chosen), all_px = Changed(none, all);
  EXPECT_GT(chosen_px, 200);
  EXPECT_GT(all_px, chosen_px + 200) << chosen_px << " " << all_px;
}

// A cloud in a camera's optical frame (x right, y down, z forward): three coloured blobs 0.6 m
// ahead. Seen from the camera, with the camera's up: the red blob (x +, y -) up and to the right
// of the blue one (x -, y +), both where the cloud projects, near the middle of the picture.
TEST(RenderToolCamera, CameraFrameCloudIsSeenFromTheCameraWithItsUp) {
  const std::string d = test::ScratchDir();
  std::ostringstream text;
  auto blob = [&](double x, double y, int r, int g, int b) {
    for (int i = 0; i < 200; ++i) {
      const double a = 0.1 * i, rad = 0.008 * std::sqrt(i / 200.0);
      text << x + rad * std::cos(a) << " " << y + rad * std::sin(a) << " " << 0.6 << " " << r << " " << g << " " << b
           << "\n";
    }
  };
  blob(0.04, -0.04, 255, 0, 0);
  blob(-0.04, 0.04, 0, 0, 255);
  test::WriteText(d + "/cam.txt", text.str());
  const auto r = test::Run(kEval + " render --no-legend --cloud " + d + "/cam.txt -o " + d + "/cam.png");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Image image = Png(d + "/cam.png");
  double red[3] = {0, 0, 0}, blue[3] = {0, 0, 0};  // count, sum x, sum y
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const std::uint8_t* p = image.row(y) + 3 * x;  // B, G, R
      double* acc = p[2] > 200 && p[1] < 60 && p[0] < 60 ? red : p[0] > 200 && p[1] < 60 && p[2] < 60 ? blue : nullptr;
      if (acc) acc[0] += 1, acc[1] += x, acc[2] += y;
    }
  ASSERT_GT(red[0], 50);
  ASSERT_GT(blue[0], 50);
  const double rx = red[1] / red[0], ry = red[2] / red[0], bx = blue[1] / blue[0], by = blue[2] / blue[0];
  EXPECT_GT(rx, bx + 50);  // red to the right (camera x)
  EXPECT_LT(ry, by - 50);  // and up (camera -y)
  // Both in front of the camera, about the middle of the picture (the cloud's middle is looked at).
  EXPECT_NEAR(0.5 * (rx + bx), image.width / 2.0, 10);
  EXPECT_NEAR(0.5 * (ry + by), image.height / 2.0, 10);
  // --frame root: z up instead, the picture is turned.
  const auto root = test::Run(kEval + " render --no-legend --frame root --cloud " + d + "/cam.txt -o " + d + "/root.png");
  ASSERT_EQ(root.exit_code, 0) << root.err;
  EXPECT_GT(Changed(image, Png(d + "/root.png")), 100);
}

}  // namespace
}  // namespace sq::render_tool_test
