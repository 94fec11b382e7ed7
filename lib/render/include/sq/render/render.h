// Pictures of a result, as in the paper's Figures 9 and 10: the cloud, the fitted superquadric, the
// hand ellipsoid and the hand frame's axes (x red, y green, z blue), and the table, drawn from a
// chosen viewpoint with a z-buffer (OpenCV for the image, the rasteriser is ours: OpenCV has no
// depth-tested triangle fill).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "sq/core/cloud.h"
#include "sq/core/mesh.h"
#include "sq/core/plane.h"
#include "sq/core/superquadric.h"
#include "sq/eval/raycast.h"
#include "sq/eval/score.h"

namespace sq {

struct RenderOptions {
  int width_px = 800;    // [64, 4096]
  int height_px = 600;   // [64, 4096]
  double focal_px = 900.0;  // > 0
  // Viewpoint [m, world frame] and the point it looks at. Unset: the target is the middle of what
  // is drawn and the eye sits 0.45 m from it towards `sensor` (the side the cloud was seen from,
  // so that the points face the picture), else in front of the robot, above and to its left.
  std::optional<Vector3d> eye, target;
  // Where the cloud was seen from [m, world frame]: decides the default eye (see above).
  std::optional<Vector3d> sensor;
  // The world direction drawn upwards on the screen (camera frame: -y, the image's up).
  Vector3d up = Vector3d::UnitZ();
  int point_radius_px = 2;  // >= 1
  double axis_length_m = 0.06;
  // The table is drawn as a translucent square of this half side around the target's foot [m]
  // (0: not drawn).
  double table_half_size_m = 0.2;
  // A legend of what is drawn (cloud, model, hand, table ...) in the top left corner.
  bool legend = true;
};

struct RenderInput {
  PointCloud cloud;                    // drawn as dots (their colour, or dark blue)
  std::optional<Superquadric> fit;     // the fitted model (orange)
  std::vector<Superquadric> fit_parts;  // the parts of a multi-part model (orange shades), instead of fit
  std::vector<HandPose> hands;         // each hand ellipsoid (green; the best first, others greyer)
  std::optional<Plane> table;          // a translucent grey square under the object
  std::optional<TriangleMesh> truth;   // the true shape, drawn as a faint grey veil
};

// PNG bytes.
Expected<std::string> RenderPng(const RenderInput& input, const RenderOptions& options);

}  // namespace sq
