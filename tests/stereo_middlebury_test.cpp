// Accuracy on the Middlebury 2014 quarter-size training pairs (skipped without ../shared/data).
// The defaults were tuned on these same four pairs: these are regression bounds, not a held-out
// score (docs/stereo-cloud.md).
#include <gtest/gtest.h>

#include <cmath>

#include "sq/stereo/stereo_evaluation.h"
#include "sq/stereo/stereo_match.h"
#include "test_support.h"

namespace sq::stereo_middlebury_test {
namespace {

void ExpectAccuracy(const char* pair, double min_within_2px) {
  SQ_REQUIRE_SHARED_DATA();
  const std::string folder = test::SharedDataDir() + "/middlebury/MiddEval3-trainingQ/" + pair;
  Expected<MiddleburyEvaluation> e = EvaluateMiddleburyPair(folder, StereoCloudOptions{});
  ASSERT_TRUE(e.ok()) << e.status().message();
  std::printf("%s: reconstructed %.4f within 2 px %.4f median relative depth error %.5f\n", pair,
              e->reconstructed_share, e->within_2px_share, e->median_relative_depth_error);
  EXPECT_GT(e->nonoccluded_pixels, 50000u);
  EXPECT_GE(e->within_2px_share, min_within_2px);
  EXPECT_GT(e->reconstructed_share, 0.99);
  EXPECT_LE(e->median_relative_depth_error, 0.004);
}

TEST(StereoMiddlebury, Adirondack) { ExpectAccuracy("Adirondack", 0.90); }
TEST(StereoMiddlebury, Recycle) { ExpectAccuracy("Recycle", 0.90); }
TEST(StereoMiddlebury, Playtable) { ExpectAccuracy("Playtable", 0.85); }
TEST(StereoMiddlebury, ArtL) { ExpectAccuracy("ArtL", 0.85); }

TEST(StereoMiddlebury, PlainSgbmIsWorse) {
  // Without padding, filling and smoothing the same matcher misses the goals (the steps matter).
  SQ_REQUIRE_SHARED_DATA();
  StereoCloudOptions o;
  o.match.pad_left = false;
  o.match.fill_holes = false;
  o.match.smooth_radius_px = 0;
  o.match.pre_filter_cap = 15;
  o.match.p1 = 600;
  Expected<MiddleburyEvaluation> e =
      EvaluateMiddleburyPair(test::SharedDataDir() + "/middlebury/MiddEval3-trainingQ/ArtL", o);
  ASSERT_TRUE(e.ok()) << e.status().message();
  EXPECT_LT(e->within_2px_share, 0.80);
  EXPECT_LT(e->reconstructed_share, 0.90);
}

}  // namespace
}  // namespace sq::stereo_middlebury_test

namespace sq::stereo_middlebury_test {
namespace {

// A pair the defaults were NOT tuned on: OpenCV's sample aloeL/aloeR.jpg (Middlebury 2006 Aloe,
// full size, JPEG) with aloeGT.png (disparity in px, 0 = unknown; no occlusion mask and no metric
// calibration, so all known pixels count, occluded ones included, and only disparity is scored).
TEST(StereoMiddlebury, AloeHeldOut) {
  SQ_REQUIRE_SHARED_DATA();
  const std::string dir = test::SharedDataDir() + "/opencv/";
  Expected<Image> left = ReadImage(dir + "aloeL.jpg"), right = ReadImage(dir + "aloeR.jpg");
  Expected<Image> truth = ReadImage(dir + "aloeGT.png", /*grey=*/true);
  ASSERT_TRUE(left.ok() && right.ok() && truth.ok());
  auto within_2px = [&](const StereoMatchOptions& o) {
    Expected<StereoMatchResult> m = MatchStereo(*left, *right, o);
    EXPECT_TRUE(m.ok()) << m.status().message();
    std::size_t known = 0, good = 0;
    for (int v = 0; v < truth->height; ++v)
      for (int u = 0; u < truth->width; ++u) {
        const int d_gt = truth->row(v)[u];
        if (d_gt == 0) continue;
        ++known;
        const float d = m->disparity.at(u, v);
        good += std::isfinite(d) && std::abs(d - d_gt) <= 2.0f ? 1 : 0;
      }
    return double(good) / double(known);
  };
  StereoMatchOptions ours;
  ours.num_disparities = 224;  // the ground truth reaches 211 px
  StereoMatchOptions plain = ours;
  plain.p1 = 600;
  plain.pre_filter_cap = 15;
  plain.pad_left = plain.fill_holes = false;
  plain.smooth_radius_px = 0;
  const double ours_share = within_2px(ours), plain_share = within_2px(plain);
  std::printf("Aloe (held out): within 2 px %.4f (plain SGBM %.4f)\n", ours_share, plain_share);
  EXPECT_GT(ours_share, plain_share + 0.03);
  EXPECT_GT(ours_share, 0.85);
}

}  // namespace
}  // namespace sq::stereo_middlebury_test
