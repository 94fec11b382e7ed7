#include "sq/io/cloud_io.h"

#include <cmath>

#include <gtest/gtest.h>

#include "sq/io/file_io.h"
#include "test_support.h"

namespace sq::cloud_io_test {
namespace {

PointCloud MakeCloud(bool colour) {
  PointCloud c;
  for (int i = 0; i < 50; ++i) {
    c.points.emplace_back(0.01 * i, -0.002 * i, 0.5 + 0.001 * i);
    if (colour) c.rgb.push_back((uint32_t(i) << 16) | (uint32_t(2 * i) << 8) | uint32_t(3 * i));
  }
  c.width = 50;
  return c;
}

class CloudRoundTrip : public ::testing::TestWithParam<CloudFormat> {};

TEST_P(CloudRoundTrip, KeepsPointsAndColour) {
  const PointCloud in = MakeCloud(true);
  auto bytes = EncodeCloud(in, GetParam());
  ASSERT_TRUE(bytes.ok()) << bytes.status().message();
  auto out = ParseCloud(*bytes, "memory");
  ASSERT_TRUE(out.ok()) << out.status().message();
  ASSERT_EQ(out->cloud.size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) EXPECT_LT((out->cloud.points[i] - in.points[i]).norm(), 1e-6);
  ASSERT_TRUE(out->cloud.has_rgb());
  EXPECT_EQ(out->cloud.rgb[7], in.rgb[7]);
}

INSTANTIATE_TEST_SUITE_P(AllFormats, CloudRoundTrip,
                         ::testing::Values(CloudFormat::kPcdAscii, CloudFormat::kPcdBinary,
                                           CloudFormat::kPcdBinaryCompressed, CloudFormat::kPlyAscii,
                                           CloudFormat::kPlyBinary, CloudFormat::kText));

TEST(CloudIo, TextWithColourAndNaN) {
  auto r = ParseCloud("# comment\n0.1 0.2 0.3 255 0 10\nnan 0 0 1 2 3\n0.4 0.5 0.6 1 2 3\n", "t.txt");
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->format, CloudFormat::kText);
  EXPECT_EQ(r->points_in_file, 3u);
  EXPECT_EQ(r->non_finite_dropped, 1u);
  ASSERT_EQ(r->cloud.size(), 2u);
  EXPECT_EQ(r->cloud.rgb[0], 0xFF000Au);
}

TEST(CloudIo, MalformedInputsNameTheProblem) {
  auto empty = ParseCloud("  \n", "e.txt");
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.status().code(), StatusCode::kInvalidInput);
  EXPECT_NE(empty.status().message().find("e.txt"), std::string::npos);

  auto ragged = ParseCloud("1 2 3\n4 5\n", "r.txt");
  ASSERT_FALSE(ragged.ok());
  EXPECT_NE(ragged.status().message().find("line 2"), std::string::npos);

  auto words = ParseCloud("1 2 3\n4 five 6\n", "w.txt");
  ASSERT_FALSE(words.ok());
  EXPECT_NE(words.status().message().find("five"), std::string::npos);

  auto json = ParseCloud("{\"superquadric\": {}}", "j.json");
  ASSERT_FALSE(json.ok());
  EXPECT_NE(json.status().message().find("JSON"), std::string::npos);

  // A PCD whose header declares more points than the data holds.
  auto bytes = EncodeCloud(MakeCloud(false), CloudFormat::kPcdBinary);
  ASSERT_TRUE(bytes.ok());
  const std::size_t body = bytes->find("DATA binary\n") + 12;
  auto truncated = ParseCloud(bytes->substr(0, body + 300), "t.pcd");  // 25 of 50 points
  ASSERT_FALSE(truncated.ok());
  EXPECT_NE(truncated.status().message().find("truncated"), std::string::npos);
}

TEST(CloudIo, AtomicWriteLeavesNoPartialFile) {
  const std::string dir = test::ScratchDir();
  EXPECT_TRUE(WriteCloud(MakeCloud(false), dir + "/a.pcd").ok());
  auto back = ReadCloud(dir + "/a.pcd");
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->cloud.size(), 50u);
  const Status bad = WriteCloud(MakeCloud(false), dir + "/no/such/dir/a.pcd");
  EXPECT_EQ(bad.code(), StatusCode::kIoError);
  EXPECT_FALSE(test::FileExists(dir + "/no/such/dir/a.pcd"));
}

TEST(CloudIo, RealIcubAndPclFiles) {
  SQ_REQUIRE_SHARED_DATA();
  const std::string d = test::SharedDataDir();
  auto bottle = ReadCloud(d + "/superquadric-lib/example-bottle");
  ASSERT_TRUE(bottle.ok()) << bottle.status().message();
  EXPECT_EQ(bottle->cloud.size(), 1481u);
  EXPECT_TRUE(bottle->cloud.has_rgb());
  auto mug = ReadCloud(d + "/pcl/table_scene_mug_stereo_textured.pcd");
  ASSERT_TRUE(mug.ok()) << mug.status().message();
  EXPECT_EQ(mug->cloud.size(), 209280u);
  EXPECT_EQ(mug->format, CloudFormat::kPcdBinaryCompressed);
  auto bunny = ReadCloud(d + "/pcl/bun0.pcd");
  ASSERT_TRUE(bunny.ok()) << bunny.status().message();
  EXPECT_EQ(bunny->cloud.size(), 397u);
  auto cube = ReadCloud(d + "/pcl/cube.ply");
  ASSERT_TRUE(cube.ok()) << cube.status().message();
  EXPECT_EQ(cube->cloud.size(), 24u);
}

}  // namespace
}  // namespace sq::cloud_io_test
