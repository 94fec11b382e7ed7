// The whole stereo path on the project's own rendered pair (known calibration and depth): no
// outside data needed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sq/stereo/stereo_cloud.h"
#include "sq/stereo/stereo_synthetic.h"

namespace sq::stereo_synthetic_test {
namespace {

struct DepthErrors {
  std::size_t finite = 0;
  double within_1pct = 0;   // share of finite points whose range is within 1 % of the truth
  double median = 0;        // median relative range error
  double object_share = 0;  // share of object pixels (mask) with a finite point
};

// Compares each finite point (left optical frame) with the scene along its own viewing ray.
DepthErrors Score(const SyntheticStereoPair& pair, const PointCloud& cloud) {
  DepthErrors e;
  std::vector<double> rel;
  for (const Vector3d& p : cloud.points) {
    if (!p.allFinite()) continue;
    ++e.finite;
    const double truth = pair.scene.RayDistance(p.normalized());
    rel.push_back(std::abs(p.norm() - truth) / truth);
  }
  if (rel.empty()) return e;
  e.within_1pct = double(std::count_if(rel.begin(), rel.end(), [](double r) { return r < 0.01; })) / rel.size();
  std::nth_element(rel.begin(), rel.begin() + rel.size() / 2, rel.end());
  e.median = rel[rel.size() / 2];
  return e;
}

const SyntheticStereoPair& RectifiedPair() {
  static const SyntheticStereoPair pair = RenderSyntheticStereoPair({});
  return pair;
}

const SyntheticStereoPair& UnrectifiedPair() {
  static const SyntheticStereoPair pair = [] {
    SyntheticStereoOptions o;
    o.right_yaw_rad = 0.02;  // 1.15 degrees of toe-in
    return RenderSyntheticStereoPair(o);
  }();
  return pair;
}

StereoCloudOptions Defaults() {
  StereoCloudOptions o;
  o.min_depth_m = 0.4;  // the scene is 0.45-1.2 m away: 105 disparities searched
  return o;
}

TEST(StereoSynthetic, RenderedPairHasTheDocumentedGeometry) {
  const SyntheticStereoPair& pair = RectifiedPair();
  ASSERT_EQ(pair.left.width, 640);
  ASSERT_EQ(pair.left.height, 480);
  EXPECT_TRUE(pair.calibration.rectified);
  EXPECT_DOUBLE_EQ(pair.calibration.baseline_m, 0.07);
  const std::size_t object = std::count(pair.object_mask.data.begin(), pair.object_mask.data.end(), 255);
  EXPECT_GT(object, 8000u);  // the ellipsoid covers about 3 % of the image
  EXPECT_LT(object, 60000u);
  // Depth at the image centre: the camera looks at (0, 0, 0.05), on the object's front.
  const float z = pair.depth_left_m[240 * 640 + 320];
  EXPECT_GT(z, 0.5);
  EXPECT_LT(z, 0.62);
}

TEST(StereoSynthetic, RectifiedPairGivesAccurateDepth) {
  const SyntheticStereoPair& pair = RectifiedPair();
  Expected<StereoCloudResult> r = ComputeStereoCloud(pair.calibration, pair.left, pair.right, Image(), Defaults());
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->cloud.width, 640u);
  EXPECT_EQ(r->cloud.height, 480u);
  EXPECT_TRUE(r->cloud.has_rgb());
  EXPECT_EQ(r->num_disparities, 112);
  const DepthErrors e = Score(pair, r->cloud);
  std::printf("rectified: %zu finite, %.4f within 1 %%, median %.5f\n", e.finite, e.within_1pct, e.median);
  EXPECT_GT(e.finite, 0.97 * 640 * 480);
  EXPECT_GT(e.within_1pct, 0.97);
  EXPECT_LT(e.median, 0.001);
}

TEST(StereoSynthetic, UnrectifiedPairIsRectifiedFirst) {
  const SyntheticStereoPair& pair = UnrectifiedPair();
  ASSERT_FALSE(pair.calibration.rectified);
  Expected<StereoCloudResult> r = ComputeStereoCloud(pair.calibration, pair.left, pair.right, Image(), Defaults());
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_NEAR(r->geometry.baseline_m, 0.07, 1e-9);
  const DepthErrors e = Score(pair, r->cloud);
  std::printf("unrectified: %zu finite, %.4f within 1 %%, median %.5f\n", e.finite, e.within_1pct, e.median);
  EXPECT_GT(e.finite, 0.90 * 640 * 480);
  EXPECT_GT(e.within_1pct, 0.96);
  EXPECT_LT(e.median, 0.0015);
  // Matching the toed-in pair as if it were rectified is far worse: the rectification matters.
  StereoCalibration wrong;
  wrong.rectified = true;
  wrong.focal_px = 600;
  wrong.cx_px = 319.5;
  wrong.cy_px = 239.5;
  wrong.baseline_m = 0.07;
  Expected<StereoCloudResult> bad = ComputeStereoCloud(wrong, pair.left, pair.right, Image(), Defaults());
  ASSERT_TRUE(bad.ok());
  EXPECT_LT(Score(pair, bad->cloud).within_1pct, 0.5);
}

TEST(StereoSynthetic, MaskKeepsTheObjectOnly) {
  const SyntheticStereoPair& pair = RectifiedPair();
  Expected<StereoCloudResult> r = ComputeStereoCloud(pair.calibration, pair.left, pair.right, pair.object_mask, Defaults());
  ASSERT_TRUE(r.ok()) << r.status().message();
  const std::size_t object = std::count(pair.object_mask.data.begin(), pair.object_mask.data.end(), 255);
  EXPECT_GT(r->finite_points, 0.97 * object);
  EXPECT_LE(r->finite_points, object);
  // Every point lies near the ellipsoid surface: its implicit function is ~1.
  const Isometry3d& world_from_left = pair.scene.world_from_left;
  std::size_t near = 0;
  for (const Vector3d& p : r->cloud.points) {
    if (!p.allFinite()) continue;
    const Vector3d q = (world_from_left * p - pair.scene.object_center_world).cwiseQuotient(pair.scene.object_semi_axes_m);
    near += std::abs(q.norm() - 1.0) < 0.05 ? 1 : 0;
  }
  EXPECT_GT(double(near) / r->finite_points, 0.95);
}

TEST(StereoSynthetic, ExtrinsicsDepthRangeAndRoi) {
  const SyntheticStereoPair& pair = RectifiedPair();
  StereoCloudOptions o = Defaults();
  o.override_output_transform = true;
  o.output_from_left = pair.scene.world_from_left;  // into the world frame: the table is z = 0
  o.output_frame = "world";
  o.max_depth_m = 0.8;
  o.roi = {0, 300, 640, 180};  // the lower part of the image: table only
  Expected<StereoCloudResult> r = ComputeStereoCloud(pair.calibration, pair.left, pair.right, Image(), o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->cloud.frame, "world");
  std::size_t on_table = 0;
  for (std::size_t i = 0; i < r->cloud.size(); ++i) {
    const Vector3d& p = r->cloud.points[i];
    if (!p.allFinite()) continue;
    EXPECT_GE(i / 640, 300u);
    on_table += std::abs(p.z()) < 0.003 ? 1 : 0;
    // Depth in the left frame within the range.
    EXPECT_LE((pair.scene.world_from_left.inverse() * p).z(), 0.8 + 1e-9);
  }
  EXPECT_GT(r->finite_points, 50000u);
  EXPECT_GT(double(on_table) / r->finite_points, 0.98);
}

TEST(StereoSynthetic, CalibrationFileExtrinsicsAreUsed) {
  const SyntheticStereoPair& pair = RectifiedPair();
  StereoCalibration c = pair.calibration;
  c.output_from_left = pair.scene.world_from_left;  // as read from `output_from_left` in a YAML file
  c.output_frame = "table";
  StereoCloudOptions o = Defaults();
  o.roi = {100, 400, 440, 80};  // table only
  Expected<StereoCloudResult> r = ComputeStereoCloud(c, pair.left, pair.right, Image(), o);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->cloud.frame, "table");
  std::size_t on_table = 0;
  for (const Vector3d& p : r->cloud.points) on_table += p.allFinite() && std::abs(p.z()) < 0.003 ? 1 : 0;
  EXPECT_GT(double(on_table), 0.98 * 440 * 80);
}

TEST(StereoSynthetic, ImagesOfDifferentSizesAreRejected) {
  const SyntheticStereoPair& pair = RectifiedPair();
  Image small = pair.right;
  small.height = 240;
  small.data.resize(std::size_t(640) * 240 * 3);
  Expected<StereoCloudResult> r = ComputeStereoCloud(pair.calibration, pair.left, small, Image(), Defaults());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidInput);
  EXPECT_NE(r.status().message().find("640x240"), std::string::npos) << r.status().message();
  // A calibration for another image size.
  StereoCalibration other = pair.calibration;
  other.width = 320;
  r = ComputeStereoCloud(other, pair.left, pair.right, Image(), Defaults());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kInvalidInput);
}

TEST(StereoSynthetic, DeterministicOutput) {
  const SyntheticStereoPair& pair = RectifiedPair();
  EXPECT_EQ(RenderSyntheticStereoPair({}).left.data, pair.left.data);
  auto a = ComputeStereoCloud(pair.calibration, pair.left, pair.right, Image(), Defaults());
  auto b = ComputeStereoCloud(pair.calibration, pair.left, pair.right, Image(), Defaults());
  ASSERT_TRUE(a.ok() && b.ok());
  for (std::size_t i = 0; i < a->cloud.size(); i += 97) {
    const Vector3d& p = a->cloud.points[i];
    const Vector3d& q = b->cloud.points[i];
    if (p.allFinite()) EXPECT_EQ(p, q);
    else EXPECT_FALSE(q.allFinite());
  }
}


// The default depth range: no point where one pixel of disparity changes the depth by more than
// 10 % (d + doffs < 10 px), an explicit --max-depth instead when given; and the VIEWPOINT is the
// left camera's centre in the output frame.
TEST(StereoSynthetic, DefaultDepthRangeFromTheDisparityResolution) {
  RectifiedGeometry g;
  g.width = 4;
  g.height = 1;
  g.focal_px = 500.0;
  g.cx_px = 2.0;
  g.cy_px = 0.0;
  g.baseline_m = 0.06;  // f B = 30 px m: the cut at 3 m (d + doffs = 10 px)
  g.doffs_px = 2.0;
  DisparityMap d;
  d.width = 4;
  d.height = 1;
  d.values = {0.001f, 7.9f, 8.1f, 58.0f};  // depths 14.99 m, 3.03 m, 2.97 m, 0.5 m
  StereoCloudOptions o;
  EXPECT_NEAR(MaxDepthFor(o, g.focal_px, g.baseline_m), 3.0, 1e-12);
  Isometry3d out_from_left = Isometry3d::Identity();
  out_from_left.translation() = Vector3d(0.1, -0.2, 0.3);
  PointCloud c = CloudFromDisparity(d, g, Image(), Image(), o, out_from_left, "out");
  EXPECT_FALSE(c.points[0].allFinite());
  EXPECT_FALSE(c.points[1].allFinite());
  EXPECT_TRUE(c.points[2].allFinite());
  EXPECT_TRUE(c.points[3].allFinite());
  EXPECT_NEAR(c.points[3].z(), 0.3 + 0.5, 1e-9);
  ASSERT_TRUE(c.sensor_origin.has_value());
  EXPECT_LT((*c.sensor_origin - out_from_left.translation()).norm(), 1e-15);
  o.max_depth_m = 1e9;  // an explicit range keeps everything
  c = CloudFromDisparity(d, g, Image(), Image(), o, out_from_left, "out");
  EXPECT_TRUE(c.points[0].allFinite());
  o.max_depth_m = 0;
  o.max_depth_step = 0.01;  // 1 %: d + doffs >= 100 px, z <= 0.3 m
  c = CloudFromDisparity(d, g, Image(), Image(), o, out_from_left, "out");
  EXPECT_FALSE(c.points[3].allFinite());
  o.max_depth_step = 0;
  EXPECT_EQ(ValidateStereoCloudOptions(o).code(), StatusCode::kInvalidArgument);

  // The rendered pair (the scene 0.45-1.2 m away, f B = 42 px m: the cut at 4.2 m) keeps every
  // point within 1.5 m and drops only far guesses.
  const SyntheticStereoPair& pair = RectifiedPair();
  StereoCloudOptions all = Defaults();
  all.max_depth_m = 1e9;
  Expected<StereoCloudResult> a = ComputeStereoCloud(pair.calibration, pair.left, pair.right, Image(), all);
  Expected<StereoCloudResult> b = ComputeStereoCloud(pair.calibration, pair.left, pair.right, Image(), Defaults());
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_NEAR(b->max_depth_m, 4.2, 1e-9);
  std::size_t near_a = 0, near_b = 0, far_b = 0;
  for (const Vector3d& p : a->cloud.points) near_a += p.allFinite() && p.z() < 1.5 ? 1 : 0;
  for (const Vector3d& p : b->cloud.points) {
    near_b += p.allFinite() && p.z() < 1.5 ? 1 : 0;
    far_b += p.allFinite() && p.z() > 4.2 + 1e-9 ? 1 : 0;
  }
  EXPECT_EQ(near_a, near_b);
  EXPECT_EQ(far_b, 0u);
  std::printf("rendered pair: %zu of %zu points kept\n", b->finite_points, a->finite_points);
}

}  // namespace
}  // namespace sq::stereo_synthetic_test
