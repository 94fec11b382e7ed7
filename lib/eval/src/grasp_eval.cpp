#include "sq/eval/grasp_eval.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace sq {

namespace {

// The table and centring checks, and the verdict, given the palm's verdict and the true centroid.
GraspCheck FinishCheck(GraspCheck k, const GraspCandidate& c, const HandDescription& hand, const Vector3d& centroid,
                       const Plane& table, const GraspCheckOptions& o) {
  const Vector3d palm = c.root_from_hand.translation();
  // The palm-side half of the posed H, densely: the hemisphere of H facing the palm.
  const Superquadric& h = c.hand_ellipsoid;
  Vector3d towards_palm = h.rotation.transpose() * (palm - h.center);
  if (towards_palm.norm() < 1e-9) towards_palm = -(h.rotation.transpose() * c.root_from_hand.linear() * hand.palm_normal_hand);
  k.table_clearance_m = std::numeric_limits<double>::infinity();
  for (const Vector3d& q : PalmSidePoints(h.size, towards_palm, o.dense_points))
    k.table_clearance_m = std::min(k.table_clearance_m, table.SignedDistance(h.WorldFromObject(q)));
  k.above_table = k.table_clearance_m >= 0.0;

  const Vector3d n = c.root_from_hand.linear() * hand.palm_normal_hand;
  const Vector3d d = h.center - centroid;
  k.centre_offset_m = (d - d.dot(n) * n).norm();
  k.centred = k.centre_offset_m <= o.centre_tolerance_m;
  k.reachable = c.reach && c.reach->reachable;
  k.ok = k.palm_outside && k.above_table && k.centred && k.reachable;
  return k;
}

}  // namespace

GraspCheck CheckGrasp(const GraspCandidate& c, const HandDescription& hand, const Superquadric& truth,
                      const Plane& table, const GraspCheckOptions& o) {
  GraspCheck k;
  k.palm_inside_outside = InsideOutside(truth, c.root_from_hand.translation());
  k.palm_outside = k.palm_inside_outside > 1.0;
  // The true superquadric is centrally symmetric, so its centroid is its centre.
  return FinishCheck(k, c, hand, truth.center, table, o);
}

GraspCheck CheckGrasp(const GraspCandidate& c, const HandDescription& hand, const TrueShape& truth,
                      const Plane& table, const GraspCheckOptions& o) {
  if (truth.kind() == TrueShape::Kind::kSuperquadric) return CheckGrasp(c, hand, truth.superquadric(), table, o);
  GraspCheck k;
  k.palm_outside = !truth.Contains(c.root_from_hand.translation());
  k.palm_inside_outside = k.palm_outside ? 2.0 : 0.0;
  return FinishCheck(k, c, hand, truth.Centroid(), table, o);
}

Plane IcubTable() { return Plane{Vector3d::UnitZ(), 0.19}; }

std::vector<TableScene> MakeTableScenes(int poses_per_object) {
  struct Shape {
    const char* name;
    Vector3d size;
    Eigen::Vector2d eps;
    Matrix3d base;  // object_from_shape orientation before the yaw (e.g. a lying cylinder)
  };
  const Matrix3d up = Matrix3d::Identity();
  const Matrix3d lying = Eigen::AngleAxisd(M_PI / 2, Vector3d::UnitX()).toRotationMatrix();
  const std::vector<Shape> shapes = {
      {"juice_bottle", {0.03, 0.03, 0.09}, {0.2, 1.0}, up},
      {"sugar_box", {0.045, 0.02, 0.085}, {0.1, 0.1}, up},
      {"jello_box", {0.045, 0.04, 0.02}, {0.1, 0.1}, up},
      {"ball", {0.035, 0.035, 0.035}, {1.0, 1.0}, up},
      {"mug", {0.04, 0.04, 0.05}, {0.1, 1.0}, up},
      {"toy", {0.06, 0.035, 0.035}, {0.5, 0.5}, up},
      {"tall_box", {0.03, 0.03, 0.11}, {0.1, 0.1}, up},
      {"lying_cylinder", {0.03, 0.03, 0.08}, {0.1, 1.0}, lying},
      {"octahedron", {0.04, 0.04, 0.05}, {1.6, 1.6}, up},
      {"wide_box", {0.08, 0.05, 0.025}, {0.2, 0.2}, up},
  };
  // Positions in front of the robot (x backward: objects at negative x), right and left of the
  // centre line, and yaw angles; pose k takes position k % 4 and yaw k * 37 degrees.
  const Vector3d positions[] = {{-0.30, 0.10, 0}, {-0.34, -0.12, 0}, {-0.27, 0.02, 0}, {-0.36, 0.16, 0}};
  std::vector<TableScene> scenes;
  const Plane table = IcubTable();
  for (const auto& s : shapes) {
    for (int k = 0; k < poses_per_object; ++k) {
      Superquadric q;
      q.size = s.size;
      q.epsilon = s.eps;
      const double yaw = (37.0 * k) * M_PI / 180.0;
      q.rotation = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix() * s.base;
      // Standing on the table: the lowest vertex of a fine mesh touches it.
      q.center = positions[k % 4];
      double lowest = std::numeric_limits<double>::infinity();
      for (const Vector3d& v : MeshSuperquadric(q, 24).vertices) lowest = std::min(lowest, table.SignedDistance(v));
      q.center.z() -= lowest;
      scenes.push_back({std::string(s.name) + "/pose" + std::to_string(k), q});
    }
  }
  return scenes;
}

Superquadric PerturbSuperquadric(const Superquadric& truth, double size_sigma, double centre_sigma_m,
                                 double angle_sigma_rad, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  Superquadric q = truth;
  for (int i = 0; i < 3; ++i) q.size[i] = truth.size[i] * std::max(0.5, 1.0 + size_sigma * n01(rng));
  for (int i = 0; i < 3; ++i) q.center[i] += centre_sigma_m * n01(rng);
  Vector3d axis;  // drawn z, y, x: the order GCC gave the one-expression form (random_draws.h)
  axis.z() = n01(rng);
  axis.y() = n01(rng);
  axis.x() = n01(rng);
  const double angle = angle_sigma_rad * n01(rng);
  if (axis.norm() > 1e-12) q.rotation = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix() * truth.rotation;
  return q;
}

}  // namespace sq
