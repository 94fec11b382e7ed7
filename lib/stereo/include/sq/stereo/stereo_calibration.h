// A stereo rig's calibration, and reading it from the files people have: OpenCV FileStorage
// (YAML or XML) holding either M1 D1 M2 D2 R T (an unrectified rig) or P1 P2 [Q] (a rectified
// one), and Middlebury's calib.txt (cam0, cam1, doffs, baseline [mm], width, height, ndisp).
//
// Frames: "left" is the left camera's optical frame (x right, y down, z forward, metres). The
// optional output_from_left transform moves the cloud into another frame (e.g. a robot's root).
#pragma once

#include <string>
#include <vector>

#include "sq/core/geometry.h"
#include "sq/core/status.h"

namespace sq {

struct StereoCalibration {
  // Image size [px] the calibration was made for; 0 when the file does not say (then the images'
  // size is used).
  int width = 0;
  int height = 0;

  // True when the images are already rectified (Middlebury, or P1 P2 given): rows correspond and
  // Z = focal_px * baseline_m / (d + doffs_px). Then K1, D1, K2, D2, R, T are unused.
  bool rectified = false;
  double focal_px = 0.0;    // rectified focal length [px]
  double cx_px = 0.0;       // principal point of the left rectified image [px]
  double cy_px = 0.0;
  double baseline_m = 0.0;  // distance between the optical centres [m], > 0
  double doffs_px = 0.0;    // cx_right - cx_left [px] (0 for OpenCV's zero-disparity rectification)

  // Unrectified rig: intrinsics (camera matrices [px]), distortion (OpenCV order k1 k2 p1 p2 [k3
  // ...]) and right_from_left = [R | T]: p_right = R p_left + T, T in metres.
  Matrix3d K1 = Matrix3d::Identity();
  Matrix3d K2 = Matrix3d::Identity();
  std::vector<double> D1, D2;
  Matrix3d R = Matrix3d::Identity();
  Vector3d T = Vector3d::Zero();

  // Disparity search range hint [px] from the file (Middlebury ndisp); 0 = none.
  int num_disparities_hint = 0;

  // Frame the cloud is written in: output_from_left maps left-camera points into it (key
  // `output_from_left`, a 4x4 matrix, and `output_frame` in the OpenCV files).
  Isometry3d output_from_left = Isometry3d::Identity();
  std::string output_frame = "left_camera_optical";
};

// Reads a calibration file, recognised by content: Middlebury calib.txt ("cam0=" line) or OpenCV
// FileStorage YAML/XML. Errors are kInvalidInput and name the file and the missing/bad field.
Expected<StereoCalibration> ReadStereoCalibration(const std::string& path);
// The same on text already in memory; `name` is used in messages.
Expected<StereoCalibration> ParseStereoCalibration(const std::string& text, const std::string& name);

// OpenCV FileStorage YAML with image_width image_height M1 D1 M2 D2 R T (unrectified) or P1 P2 Q
// (rectified), plus output_from_left/output_frame; ParseStereoCalibration reads it back.
Expected<std::string> EncodeStereoCalibrationYaml(const StereoCalibration& calibration);

// A rigid transform from text holding 12 (rows of [R | t]) or 16 (a 4x4 matrix, last row 0 0 0 1)
// numbers, in any separators (spaces, commas, brackets, newlines). The rotation must be
// orthonormal within 1e-4. `name` is used in messages.
Expected<Isometry3d> ParseRigidTransform(const std::string& text, const std::string& name);

}  // namespace sq
