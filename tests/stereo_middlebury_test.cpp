// Accuracy on the Middlebury 2014 quarter-size training pairs (skipped without ../shared/data).
// The defaults were tuned on these same four pairs: these are regression bounds, not a held-out
// score (see README, "stereo-cloud").
#include <gtest/gtest.h>

#include "sq/stereo_evaluation.h"
#include "test_support.h"

namespace sq {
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
}  // namespace sq
