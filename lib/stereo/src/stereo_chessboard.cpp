#include "sq/stereo/stereo_chessboard.h"

#include <chrono>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "sq/io/file_io.h"
#include "sq/stereo/stereo_image.h"
#include "stereo_cv.h"

namespace sq {
namespace {

Expected<std::vector<cv::Point2f>> FindCorners(const std::string& path, const ChessboardOptions& o, cv::Size* size) {
  Expected<Image> image = ReadImage(path, /*grey=*/true);
  if (!image.ok()) return image.status();
  const cv::Size this_size(image->width, image->height);
  if (size->width == 0) *size = this_size;
  if (this_size != *size)
    return InvalidInput(DisplayName(path) + ": the image is " + std::to_string(this_size.width) + "x" +
                        std::to_string(this_size.height) + ", the first one " + std::to_string(size->width) + "x" +
                        std::to_string(size->height));
  const cv::Mat grey = internal::MatView(*image);
  std::vector<cv::Point2f> corners;
  const bool found = cv::findChessboardCorners(grey, cv::Size(o.corners_x, o.corners_y), corners,
                                               cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
  if (!found)
    return InvalidInput(DisplayName(path) + ": chessboard with " + std::to_string(o.corners_x) + "x" +
                        std::to_string(o.corners_y) + " inner corners not found");
  cv::cornerSubPix(grey, corners, cv::Size(11, 11), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 30, 0.01));
  return corners;
}

std::vector<double> ToVector(const cv::Mat& m) {
  cv::Mat d;
  m.convertTo(d, CV_64F);
  return std::vector<double>(d.begin<double>(), d.end<double>());
}

}  // namespace

Expected<StereoCalibrationRun> CalibrateStereoFromChessboards(const std::vector<std::string>& left_paths,
                                                              const std::vector<std::string>& right_paths,
                                                              const ChessboardOptions& o) {
  if (o.corners_x < 2 || o.corners_y < 2) return InvalidArgument("the board needs at least 2x2 inner corners");
  if (!(o.square_m > 0)) return InvalidArgument("the square size must be positive");
  if (left_paths.size() != right_paths.size())
    return InvalidArgument("as many left images as right images are needed (got " + std::to_string(left_paths.size()) +
                           " and " + std::to_string(right_paths.size()) + ")");
  if (left_paths.size() < 3) return InvalidArgument("at least 3 chessboard pairs are needed");
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<cv::Point3f> board;
  for (int y = 0; y < o.corners_y; ++y)
    for (int x = 0; x < o.corners_x; ++x) board.emplace_back(float(x * o.square_m), float(y * o.square_m), 0.0f);
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> left_points, right_points;
  cv::Size size;
  for (std::size_t i = 0; i < left_paths.size(); ++i) {
    Expected<std::vector<cv::Point2f>> l = FindCorners(left_paths[i], o, &size);
    if (!l.ok()) return l.status();
    Expected<std::vector<cv::Point2f>> r = FindCorners(right_paths[i], o, &size);
    if (!r.ok()) return r.status();
    left_points.push_back(*l);
    right_points.push_back(*r);
    object_points.push_back(board);
  }
  StereoCalibrationRun run;
  run.pairs = left_paths.size();
  try {
    cv::Mat k1, d1, k2, d2, rvecs, tvecs;
    run.left_rms_px = cv::calibrateCamera(object_points, left_points, size, k1, d1, rvecs, tvecs);
    run.right_rms_px = cv::calibrateCamera(object_points, right_points, size, k2, d2, rvecs, tvecs);
    cv::Mat r, t, e, f;
    run.rms_px = cv::stereoCalibrate(object_points, left_points, right_points, k1, d1, k2, d2, size, r, t, e, f,
                                     cv::CALIB_USE_INTRINSIC_GUESS,
                                     cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-6));
    StereoCalibration& c = run.calibration;
    c.width = size.width;
    c.height = size.height;
    c.K1 = internal::FromCv(k1);
    c.K2 = internal::FromCv(k2);
    c.D1 = ToVector(d1);
    c.D2 = ToVector(d2);
    c.R = internal::FromCv(r);
    c.T = Vector3d(t.at<double>(0), t.at<double>(1), t.at<double>(2));
  } catch (const cv::Exception& ex) {
    return SolverFailure(std::string("stereo calibration failed: ") + ex.what());
  }
  run.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return run;
}

nlohmann::json StereoCalibrationRun::ToJson() const {
  return {{"rms_px", rms_px},
          {"left_rms_px", left_rms_px},
          {"right_rms_px", right_rms_px},
          {"pairs", pairs},
          {"baseline_m", calibration.T.norm()},
          {"time_ms", time_ms}};
}

}  // namespace sq
