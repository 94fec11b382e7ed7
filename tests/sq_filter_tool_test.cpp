// sq-filter as a program: pipes, side outputs, exit codes, messages, and no output file when it
// fails. Scenes are synthetic (filter_test_scene.h) and written to a scratch directory.
#include <gtest/gtest.h>

#include "filter_test_scene.h"
#include "sq/io/cloud_io.h"
#include "sq/io/json_io.h"
#include "test_support.h"

namespace sq::sq_filter_tool_test {
namespace {



class SqFilterToolTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::ScratchDir();
    test::SceneSpec spec;
    spec.objects = {test::SceneObject{{-0.1, 0.0}, {0.03, 0.03, 0.06}, {0.3, 0.3}, 900},
                    test::SceneObject{{0.1, 0.05}, {0.025, 0.025, 0.03}, {1.0, 1.0}, 500}};
    spec.camera = Eigen::Vector3d(0.0, -0.5, 0.5);
    scene_ = test::MakeTableScene(spec);
    scene_path_ = dir_ + "/scene.pcd";
    ASSERT_TRUE(WriteCloud(scene_.cloud, scene_path_).ok());
    tool_ = test::ToolPath("sq-filter");
    // The scene is in a world frame: give the camera as the viewpoint.
    common_ = " --viewpoint 0,-0.5,0.5";
  }
  std::string dir_, scene_path_, tool_, common_;
  test::Scene scene_;
};

TEST_F(SqFilterToolTest, HelpVersionAndBadFlags) {
  auto help = test::Run(tool_ + " --help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* option : {"--voxel", "--density-radius", "--density-min", "--outlier-k", "--plane", "--table",
                             "--all", "--near", "--in-box", "--crop", "--up", "--table-side", "--report"})
    EXPECT_NE(help.out.find(option), std::string::npos) << option;
  EXPECT_EQ(test::Run(tool_ + " --version").exit_code, 0);
  EXPECT_EQ(test::Run(tool_ + " --no-such-flag " + scene_path_).exit_code, 2);
  EXPECT_EQ(test::Run(tool_ + " --voxel -1 " + scene_path_).exit_code, 2);
  EXPECT_EQ(test::Run(tool_ + " --plane sideways " + scene_path_).exit_code, 2);
  EXPECT_EQ(test::Run(tool_ + " --plane off --table t.json " + scene_path_).exit_code, 2);
  EXPECT_EQ(test::Run(tool_ + " --all " + scene_path_).exit_code, 2);  // --all needs -o FILE
  EXPECT_EQ(test::Run(tool_ + " --near 0,0,0 --in-box 0,0,0,1,1,1 " + scene_path_).exit_code, 2);
}

TEST_F(SqFilterToolTest, StdinToStdoutWithTableAndVerboseSteps) {
  const std::string table = dir_ + "/table.json", out = dir_ + "/object.pcd";
  auto r = test::Run("cat " + scene_path_ + " | " + tool_ + common_ + " -v --table " + table + " > " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* step : {"finite", "downsample", "density", "outliers", "plane", "cluster", "choose"})
    EXPECT_NE(r.err.find(std::string(step) + ": "), std::string::npos) << step << "\n" << r.err;
  EXPECT_NE(r.err.find("removed"), std::string::npos);
  EXPECT_NE(r.err.find(" ms"), std::string::npos);

  auto plane_json = ReadJsonFile(table);
  ASSERT_TRUE(plane_json.ok());
  ASSERT_TRUE(plane_json->contains("plane"));
  auto plane = PlaneFromJson(*plane_json, "table.json");
  ASSERT_TRUE(plane.ok());
  EXPECT_LT(test::AngleDeg(plane->normal, scene_.truth.normal), 0.5);
  EXPECT_NEAR(plane->offset, scene_.truth.offset, 0.002);

  auto object = ReadCloud(out);
  ASSERT_TRUE(object.ok()) << object.status().message();
  // The largest object, with its colour tags intact.
  EXPECT_GT(object->cloud.size(), 100u);
  EXPECT_EQ(test::CountTag(object->cloud, test::ObjectTag(0)), object->cloud.size());
}

TEST_F(SqFilterToolTest, AllWritesNumberedClustersAndReportCounts) {
  const std::string stem = dir_ + "/objects.ply", report = dir_ + "/report.json";
  auto r = test::Run(tool_ + common_ + " " + scene_path_ + " --all -o " + stem + " --report " + report);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (int k = 0; k < 2; ++k) {
    auto c = ReadCloud(dir_ + "/objects_" + std::to_string(k) + ".ply");
    ASSERT_TRUE(c.ok()) << c.status().message();
    EXPECT_EQ(test::CountTag(c->cloud, test::ObjectTag(k)), c->cloud.size());
  }
  EXPECT_FALSE(test::FileExists(dir_ + "/objects_2.ply"));
  auto j = ReadJsonFile(report);
  ASSERT_TRUE(j.ok());
  EXPECT_EQ((*j)["clusters"].size(), 2u);
  EXPECT_EQ((*j)["steps"].size(), 8u);
  EXPECT_EQ((*j)["steps"][0]["points_in"].get<std::size_t>(), scene_.cloud.size());
  EXPECT_EQ((*j)["plane"].size(), 4u);
}

TEST_F(SqFilterToolTest, ChoiceByPointAndTextOutput) {
  const std::string out = dir_ + "/second.txt";
  const Eigen::Vector3d c = scene_.objects[1].center;
  auto r = test::Run(tool_ + common_ + " " + scene_path_ + " --near " + std::to_string(c.x()) + "," + std::to_string(c.y()) +
               "," + std::to_string(c.z()) + " -o " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto object = ReadCloud(out);
  ASSERT_TRUE(object.ok());
  EXPECT_EQ(object->format, CloudFormat::kText);
  EXPECT_EQ(test::CountTag(object->cloud, test::ObjectTag(1)), object->cloud.size());
}

TEST_F(SqFilterToolTest, BadInputExitsWithoutOutput) {
  const std::string out = dir_ + "/out.pcd", table = dir_ + "/t.json";
  // An empty cloud.
  test::WriteText(dir_ + "/empty.txt", "");
  auto empty = test::Run(tool_ + " " + dir_ + "/empty.txt -o " + out);
  EXPECT_EQ(empty.exit_code, 3) << empty.err;
  EXPECT_NE(empty.err.find("empty.txt"), std::string::npos) << empty.err;
  // A crop box that removes every point.
  auto cropped = test::Run(tool_ + " " + scene_path_ + " --crop 5,5,5,6,6,6 -o " + out);
  EXPECT_EQ(cropped.exit_code, 3);
  EXPECT_NE(cropped.err.find("crop step removed every point"), std::string::npos) << cropped.err;
  // No plane where one is required (only the objects' points, a plane needing 60% of them).
  PointCloud objects;
  for (std::size_t i = 0; i < scene_.cloud.size(); ++i)
    if (scene_.cloud.rgb[i] == test::ObjectTag(1)) objects.points.push_back(scene_.cloud.points[i]);
  ASSERT_TRUE(WriteCloud(objects, dir_ + "/ball.pcd").ok());
  auto no_plane = test::Run(tool_ + " " + dir_ + "/ball.pcd --plane-min-fraction 0.9 --table " + table + " -o " + out);
  EXPECT_EQ(no_plane.exit_code, 4) << no_plane.err;
  EXPECT_NE(no_plane.err.find("no plane"), std::string::npos) << no_plane.err;
  // A file that is not a cloud.
  test::WriteText(dir_ + "/junk.pcd", "# .PCD v0.7\nFIELDS x y z\nPOINTS banana\n");
  EXPECT_EQ(test::Run(tool_ + " " + dir_ + "/junk.pcd -o " + out).exit_code, 3);
  EXPECT_FALSE(test::FileExists(out));
  EXPECT_FALSE(test::FileExists(table));
  // Nothing on stdout either when it fails in a pipe.
  auto piped = test::Run("cat " + scene_path_ + " | " + tool_ + " --crop 5,5,5,6,6,6");
  EXPECT_EQ(piped.exit_code, 3);
  EXPECT_TRUE(piped.out.empty());
}

}  // namespace
}  // namespace sq::sq_filter_tool_test
