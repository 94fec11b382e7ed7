// Stereo calibration from OpenCV's sample chessboard pairs (skipped without ../shared/data), and
// a board that is not there.
#include <gtest/gtest.h>

#include "sq/stereo/stereo_chessboard.h"
#include "sq/stereo/stereo_cloud.h"
#include "sq/stereo/stereo_image.h"
#include "sq/stereo/stereo_synthetic.h"
#include "test_support.h"

namespace sq::stereo_chessboard_test {
namespace {

// OpenCV's sample stereo chessboards in ../shared/data/opencv (pair 10 is not there).
void OpenCvSamplePairs(std::vector<std::string>* left, std::vector<std::string>* right) {
  const std::string dir = test::SharedDataDir() + "/opencv/";
  for (const char* n : {"01", "02", "03", "04", "05", "06", "07", "08", "09", "11", "12", "13", "14"}) {
    left->push_back(dir + "left" + n + ".jpg");
    right->push_back(dir + "right" + n + ".jpg");
  }
}

TEST(StereoChessboard, OpenCvSamplePairs) {
  SQ_REQUIRE_SHARED_DATA();
  std::vector<std::string> left, right;
  OpenCvSamplePairs(&left, &right);
  Expected<StereoCalibrationRun> run = CalibrateStereoFromChessboards(left, right, ChessboardOptions{});
  ASSERT_TRUE(run.ok()) << run.status().message();
  std::printf("RMS %.4f px, baseline %.4f m\n", run->rms_px, run->calibration.T.norm());
  EXPECT_EQ(run->pairs, 13u);
  EXPECT_LT(run->rms_px, 0.6);
  EXPECT_GT(run->rms_px, 0.05);
  // A horizontal rig, right camera at +x of the left (T = -R c_right, so T.x < 0), about 8 cm.
  EXPECT_LT(run->calibration.T.x(), 0.0);
  EXPECT_NEAR(run->calibration.T.norm(), 0.083, 0.01);
  // The focal length agrees with OpenCV's own sample result (intrinsics.yml: 534.8 px).
  EXPECT_NEAR(run->calibration.K1(0, 0), 534.8, 15.0);
}

TEST(StereoChessboard, BoardNotFoundNamesTheFile) {
  const std::string dir = test::ScratchDir();
  // A small textured image without a board (the synthetic pair's renderer at 160x120).
  SyntheticStereoOptions o;
  o.width = 160;
  o.height = 120;
  o.focal_px = 150;
  o.supersample = 1;
  ASSERT_TRUE(WriteImagePng(RenderSyntheticStereoPair(o).left, dir + "/left.png").ok());
  std::vector<std::string> files(3, dir + "/left.png");
  Expected<StereoCalibrationRun> run = CalibrateStereoFromChessboards(files, files, ChessboardOptions{});
  ASSERT_FALSE(run.ok());
  EXPECT_EQ(run.status().code(), StatusCode::kInvalidInput);
  EXPECT_NE(run.status().message().find(dir + "/left.png: chessboard with 9x6 inner corners not found"),
            std::string::npos)
      << run.status().message();
  run = CalibrateStereoFromChessboards({dir + "/missing.png", dir + "/a", dir + "/b"}, files, ChessboardOptions{});
  ASSERT_FALSE(run.ok());
  EXPECT_NE(run.status().message().find("missing.png"), std::string::npos);
}


// The default depth range on a real pair: without it near-zero disparities put points tens of
// kilometres away; with it nothing lies beyond 0.1 f B (one disparity pixel = 10 % of the depth).
TEST(StereoChessboard, DefaultDepthRangeDropsTheFarPoints) {
  SQ_REQUIRE_SHARED_DATA();
  std::vector<std::string> left, right;
  OpenCvSamplePairs(&left, &right);
  Expected<StereoCalibrationRun> run = CalibrateStereoFromChessboards(left, right, ChessboardOptions{});
  ASSERT_TRUE(run.ok()) << run.status().message();
  Expected<Image> l = ReadImage(left[0]), r = ReadImage(right[0]);
  ASSERT_TRUE(l.ok() && r.ok());
  StereoCloudOptions all;
  all.max_depth_m = 1e12;
  Expected<StereoCloudResult> a = ComputeStereoCloud(run->calibration, *l, *r, Image(), all);
  Expected<StereoCloudResult> d = ComputeStereoCloud(run->calibration, *l, *r, Image(), StereoCloudOptions{});
  ASSERT_TRUE(a.ok() && d.ok());
  const double cut = 0.1 * d->geometry.focal_px * d->geometry.baseline_m;
  EXPECT_NEAR(d->max_depth_m, cut, 1e-9);
  std::printf("cut %.3f m (f %.1f px, B %.4f m), %zu of %zu points kept\n", cut, d->geometry.focal_px,
              d->geometry.baseline_m, d->finite_points, a->finite_points);
  std::size_t far = 0, beyond = 0;
  for (const Vector3d& p : a->cloud.points) far += p.allFinite() && p.z() > 50.0 ? 1 : 0;
  for (const Vector3d& p : d->cloud.points)  // depth along the rectified axis, where the cut is
    beyond += p.allFinite() && (d->geometry.rect_from_left * p).z() > cut * (1 + 1e-9) ? 1 : 0;
  EXPECT_GT(far, 100u);  // measured: 1,001
  EXPECT_EQ(beyond, 0u);
  EXPECT_GT(d->finite_points, a->finite_points / 2);  // the board and the room stay
}

}  // namespace
}  // namespace sq::stereo_chessboard_test
