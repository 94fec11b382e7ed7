// A synthetic stereo pair rendered by ray casting, with known calibration and depth: a textured
// ellipsoid standing on a textured table, seen from above by a horizontal rig (for tests, the
// benchmark and the demo, scripts/demo.sh, without any outside data).
//
// World frame: the table is z = 0 (z up); the object is an axis-aligned ellipsoid resting on it.
// Both cameras share one camera matrix and no distortion; the right camera sits baseline_m along
// the left camera's x axis, turned by right_yaw_rad about its own y axis (toe-in), which makes the
// pair unrectified (calibration M1 D1 M2 D2 R T) unless the yaw is 0 (calibration P1 P2).
// The texture is a 3-D value noise of the surface point, so both views see the same pattern;
// shading is Lambertian (view independent); each pixel averages supersample^2 rays.
#pragma once

#include <cstdint>

#include "sq/core/geometry.h"
#include "sq/stereo/stereo_calibration.h"
#include "sq/stereo/stereo_image.h"

namespace sq {

struct SyntheticStereoOptions {
  int width = 640;            // [px]
  int height = 480;
  double focal_px = 600.0;    // both cameras
  double baseline_m = 0.07;   // iCub-like eye distance
  double right_yaw_rad = 0.0; // toe-in of the right camera; != 0 gives an unrectified pair
  int supersample = 2;        // rays per pixel side, 1..4
  double noise_grey = 1.0;    // std. dev. of the per-pixel image noise [grey levels], >= 0
  std::uint64_t seed = 1;     // texture and noise
};

struct SyntheticStereoScene {
  Isometry3d world_from_left = Isometry3d::Identity();  // left optical frame in the world
  Vector3d object_center_world = Vector3d(0.0, 0.0, 0.07);
  Vector3d object_semi_axes_m = Vector3d(0.05, 0.04, 0.07);

  // Distance [m] along the unit direction `dir_left` from the left camera's centre to the first
  // surface, +inf when the ray misses; on_object says whether it hit the ellipsoid.
  double RayDistance(const Vector3d& dir_left, bool* on_object = nullptr) const;
};

struct SyntheticStereoPair {
  Image left, right;               // 3 channels
  Image object_mask;               // grey, left image: 255 where the pixel centre sees the object
  StereoCalibration calibration;   // exact
  SyntheticStereoScene scene;
  std::vector<float> depth_left_m; // Z [m] in the left optical frame at each left pixel centre
};

SyntheticStereoPair RenderSyntheticStereoPair(const SyntheticStereoOptions& options = {});

}  // namespace sq
