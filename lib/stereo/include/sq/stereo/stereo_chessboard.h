// Stereo calibration from chessboard image pairs (OpenCV findChessboardCorners + cornerSubPix,
// calibrateCamera per camera for a starting point, then stereoCalibrate refining both cameras and
// the right_from_left transform together).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sq/stereo/stereo_calibration.h"

namespace sq {

struct ChessboardOptions {
  // Inner corners per row and per column of the board (9x6 for OpenCV's sample board), >= 2.
  int corners_x = 9;
  int corners_y = 6;
  // Side of a square [m], > 0: the unit of the calibration's T.
  double square_m = 0.025;
};

struct StereoCalibrationRun {
  StereoCalibration calibration;  // unrectified: K1 D1 K2 D2 R T
  double rms_px = 0.0;            // stereoCalibrate's RMS reprojection error over both cameras
  double left_rms_px = 0.0;       // calibrateCamera's RMS per camera (starting point)
  double right_rms_px = 0.0;
  std::size_t pairs = 0;
  double time_ms = 0.0;
  nlohmann::json ToJson() const;
};

// Needs at least 3 pairs; every image must show the whole board (kInvalidInput naming the file
// otherwise) and all images must have one size.
Expected<StereoCalibrationRun> CalibrateStereoFromChessboards(const std::vector<std::string>& left_paths,
                                                              const std::vector<std::string>& right_paths,
                                                              const ChessboardOptions& options);

}  // namespace sq
