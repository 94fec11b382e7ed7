// Judging a grasp offline against the TRUE shape (docs/method.md section 6), and the generated
// table scenes the tests and bench/grasp_bench.cpp use. Every figure these give is a geometric
// proxy, not a robot success rate.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sq/core/plane.h"
#include "sq/core/superquadric.h"
#include "sq/eval/true_shape.h"
#include "sq/grasp/grasp.h"
#include "sq/grasp/robot.h"

namespace sq {

struct GraspCheckOptions {
  // Points checked on H's palm-side half (denser than the optimiser's L). Default 2000.
  int dense_points = 2000;
  // The hand ellipsoid's centre must lie within this of the object's centroid, measured
  // perpendicular to the palm normal [m]. Default 0.02.
  double centre_tolerance_m = 0.02;
};

struct GraspCheck {
  double palm_inside_outside = 0.0;   // F_true(palm); > 1 outside
  bool palm_outside = false;
  double table_clearance_m = 0.0;     // min of h over the dense palm-side half of H (true plane)
  bool above_table = false;           // table_clearance_m >= 0
  double centre_offset_m = 0.0;       // |(c_H - c_O) minus its palm-normal component|
  bool centred = false;
  bool reachable = false;             // the candidate's IK said so
  bool ok = false;                    // all four
};

// `truth` is the true object (root frame), `table` the true support plane; the palm normal comes
// from the hand description of the candidate's hand.
GraspCheck CheckGrasp(const GraspCandidate& candidate, const HandDescription& hand, const Superquadric& truth,
                      const Plane& table, const GraspCheckOptions& options = {});
// The same checks against a posed true shape of a benchmark scene (scene.h): a superquadric as
// above, or a mesh (e.g. a YCB object): the palm outside the solid (TrueShape::Contains;
// palm_inside_outside is then 2 outside, 0 inside), the centre offset from the solid's centroid.
GraspCheck CheckGrasp(const GraspCandidate& candidate, const HandDescription& hand, const TrueShape& truth,
                      const Plane& table, const GraspCheckOptions& options = {});

struct TableScene {
  std::string name;     // "sugar_box/pose2"
  Superquadric truth;   // root frame, standing on the table
};

// The iCub table z = -0.19 m in the root frame.
Plane IcubTable();

// Objects standing on the iCub table in front of the robot (x -0.26..-0.36 m, y -0.16..0.16 m),
// several yaw angles: six household-like objects (a juice bottle, a sugar box, a jello box, a ball,
// a mug, a toy) and other shapes (tall box, lying cylinder, octahedron-like, wide flat box).
// `poses_per_object` poses each (1..8), deterministic.
std::vector<TableScene> MakeTableScenes(int poses_per_object);

// A model as a fit might return it: sizes scaled by (1 + N(0, size_sigma)), the centre moved by
// N(0, centre_sigma_m) per axis, the rotation turned by N(0, angle_sigma_rad) about a random axis.
// Deterministic in seed.
Superquadric PerturbSuperquadric(const Superquadric& truth, double size_sigma, double centre_sigma_m,
                                 double angle_sigma_rad, std::uint64_t seed);

}  // namespace sq
