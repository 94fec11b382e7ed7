#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <random>

#include "sq/eval/grasp_eval.h"
#include "sq/eval/scene.h"
#include "sq/fit/fit.h"
#include "sq/grasp/grasp.h"
#include "sq/grasp/robot.h"
#include "test_support.h"

namespace sq::grasp_test {
namespace {

using test::Icub;

TEST(PalmSidePoints, DistinctEvenAndOnThePalmSideHalf) {
  const Vector3d size(0.03, 0.06, 0.03);
  const Vector3d towards(0, 0, -1);
  for (int count : {19, 32, 46}) {
    const auto pts = PalmSidePoints(size, towards, count);
    ASSERT_EQ(static_cast<int>(pts.size()), count);
    std::vector<double> nearest(count, 1e9);
    for (int i = 0; i < count; ++i) {
      EXPECT_NEAR(InsideOutside(size, Eigen::Vector2d(1, 1), pts[i]), 1.0, 1e-9);
      EXPECT_LE(pts[i].z(), 1e-12);  // the palm-side half
      for (int j = 0; j < count; ++j)
        if (i != j) nearest[i] = std::min(nearest[i], (pts[i] - pts[j]).norm());
    }
    const double lo = *std::min_element(nearest.begin(), nearest.end());
    const double hi = *std::max_element(nearest.begin(), nearest.end());
    EXPECT_GT(lo, 0.004) << count;  // distinct, not clustered
    EXPECT_LT(hi / lo, 4.0) << count;  // evenly spread (the ellipsoid is 2:1)
  }
}

// The analytic gradient and Jacobian Ipopt gets, against central differences of the values.
TEST(GraspProblem, AnalyticDerivativesMatchFiniteDifferences) {
  const RobotDescription robot = Icub();
  Superquadric obj;
  obj.size = Vector3d(0.04, 0.03, 0.07);
  obj.epsilon = Eigen::Vector2d(0.3, 0.8);
  obj.rotation = RotationFromRpy(Vector3d(0.1, -0.2, 0.7));
  obj.center = Vector3d(-0.3, 0.1, -0.11);
  Superquadric obstacle = obj;
  obstacle.center += Vector3d(0.0, -0.15, 0.0);
  for (int variant = 0; variant < 3; ++variant) {
    GraspOptions o;
    o.cost = variant == 0 ? GraspCost::kInsideOutside : GraspCost::kInsideOutsidePowerE1;
    o.table.exact_constraint = variant != 2;
    o.obstacles = {obstacle};
    const Plane table{Vector3d(0.1, -0.05, 1.0).normalized(), 0.19};
    const Matrix3d r0 = RotationFromRpy(Vector3d(-1.2, 0.3, 2.9));
    Eigen::Matrix<double, 6, 1> x;
    x << -0.29, 0.16, -0.08, 0.2, -0.1, 0.3;
    auto ev = EvaluateGraspProblem(obj, table, robot, *robot.FindHand("right"), o, r0, x);
    ASSERT_TRUE(ev.ok());
    // palm, table (H, then the hand's 4 table_points), 2 cones, centring, the obstacle
    ASSERT_EQ(ev->constraints.size(), 1 + (o.table.exact_constraint ? 1 : 32) + 4 + 2 + 1 + 33);
    for (int i = 0; i < 6; ++i) {
      const double h = 1e-6;
      Eigen::Matrix<double, 6, 1> xp = x, xm = x;
      xp[i] += h;
      xm[i] -= h;
      auto ep = EvaluateGraspProblem(obj, table, robot, *robot.FindHand("right"), o, r0, xp);
      auto em = EvaluateGraspProblem(obj, table, robot, *robot.FindHand("right"), o, r0, xm);
      const double fd = (ep->objective - em->objective) / (2 * h);
      EXPECT_NEAR(ev->gradient[i], fd, 1e-5 * std::max(1.0, std::abs(fd))) << "variable " << i;
      const Eigen::VectorXd jd = (ep->constraints - em->constraints) / (2 * h);
      for (int k = 0; k < jd.size(); ++k)
        EXPECT_NEAR(ev->jacobian(k, i), jd[k], 1e-5 * std::max(1.0, std::abs(jd[k]))) << "constraint " << k << " var " << i;
    }
  }
}

// The table constraint is the exact lowest point of H's continuous palm-side half: never above the
// lowest of many points sampled on that half, and within their sampling resolution of it; for poses
// whose lowest point lies inside the half and on its rim (both branches of the closed form).
TEST(GraspProblem, ExactTableConstraintIsTheLowestPointOfThePalmSideHalf) {
  const RobotDescription robot = Icub();
  const HandDescription& hand = *robot.FindHand("right");
  Superquadric obj;
  obj.size = Vector3d(0.03, 0.03, 0.05);
  obj.center = Vector3d(-0.3, 0.1, -0.13);
  const Plane table{Vector3d(0.1, -0.05, 1.0).normalized(), 0.19};
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(-3.0, 3.0);
  int rim = 0, inside = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Matrix3d r0 = RotationFromRpy(Vector3d(angle(rng), angle(rng), angle(rng)));
    Eigen::Matrix<double, 6, 1> x;
    x << -0.3, 0.1, -0.05, 0.0, 0.0, 0.0;
    auto ev = EvaluateGraspProblem(obj, table, robot, hand, GraspOptions{}, r0, x);
    ASSERT_TRUE(ev.ok());
    const double exact = ev->constraints[1];
    // Dense samples of the same half (what CheckGrasp tests).
    const Vector3d size = hand.ellipsoid_size_m;  // not stretched: the object is shorter than 0.06
    double lowest = 1e9;
    for (const Vector3d& q : PalmSidePoints(size, -hand.ellipsoid_center_hand, 20000))
      lowest = std::min(lowest, table.SignedDistance(x.head<3>() + r0 * (hand.ellipsoid_center_hand + q)));
    EXPECT_LE(exact, lowest + 1e-9) << trial;
    EXPECT_GE(exact, lowest - 1e-3) << trial;
    // Which branch: the palm-side half's lowest point is on the rim when the full ellipsoid's
    // lowest point lies on the other half.
    const Vector3d towards_palm_root = r0 * (-hand.ellipsoid_center_hand);
    (towards_palm_root.dot(table.normal) > 0.0 ? rim : inside) += 1;
  }
  EXPECT_GT(rim, 5);
  EXPECT_GT(inside, 5);
}

// The end-to-end check (CheckGrasp) on a small deterministic set: the ten shapes of
// MakeTableScenes, one pose each, exact and with fit-like errors; both hands; the chosen grasp
// judged against the TRUE shape and table.
TEST(Grasp, ChosenGraspsPassTheGeometricChecksAgainstTheTruth) {
  const RobotDescription robot = Icub();
  const Plane table = IcubTable();
  int total = 0, ok = 0;
  for (const TableScene& scene : MakeTableScenes(1)) {
    for (int noise = 0; noise < 2; ++noise) {
      const Superquadric model =
          noise == 0 ? scene.truth : PerturbSuperquadric(scene.truth, 0.05, 0.003, 0.05, 100 + total);
      const GraspResult r = ComputeGrasps(model, table, robot, {"right", "left"}, GraspOptions{});
      ++total;
      ASSERT_TRUE(r.status.ok()) << scene.name << ": " << r.status.message();
      ASSERT_GE(r.best, 0);
      const GraspCandidate& g = r.grasps[r.best];
      EXPECT_TRUE(g.feasible);
      const GraspCheck c = CheckGrasp(g, *robot.FindHand(g.hand), scene.truth, table);
      // The optimiser's own constraints hold on the model.
      EXPECT_GE(g.table_clearance_m, robot.table_margin_m - 1e-4) << scene.name;
      EXPECT_GE(g.palm_clearance_m, GraspOptions{}.hand.palm_clearance_m - 1e-4) << scene.name;
      for (const auto& cone : g.cones) EXPECT_LE(cone.angle_rad, cone.half_angle_rad + 1e-3) << scene.name;
      EXPECT_TRUE(g.in_workspace);
      // The pre-grasp is 0.075 m back along the fingers and 0.015 m off the palm.
      const Vector3d back = g.root_from_hand.inverse() * g.root_from_pregrasp.translation();
      EXPECT_NEAR(back.x(), -0.075, 1e-9);
      EXPECT_NEAR(std::abs(back.z()), 0.015, 1e-9);
      if (c.ok) ++ok;
      else
        std::cout << "not ok: " << scene.name << " noise " << noise << ": palm F " << c.palm_inside_outside << ", clearance "
                      << c.table_clearance_m << ", centre offset " << c.centre_offset_m << ", reachable "
                      << c.reachable << "\n";
    }
  }
  EXPECT_EQ(total, 20);
  EXPECT_GE(ok, 19);
}

// The pregrasp gets its own IK, from the grasp's joints; joints near their limits are reported by
// name; on the table scenes the margin leaves fewer hands with a joint within 2 deg of a limit,
// as many reachable and as accurate.
TEST(Grasp, PregraspIkAndJointsNearLimits) {
  const RobotDescription robot = Icub();
  const Plane table = IcubTable();
  GraspOptions off;
  off.reachability.ik.joint_limit_margin_rad = 0.0;
  const double two_deg = 2.0 * M_PI / 180.0;
  int reachable[2] = {0, 0}, near[2] = {0, 0}, pregrasp_reachable = 0;
  double worst_error[2] = {0.0, 0.0};
  for (const TableScene& scene : MakeTableScenes(1)) {
    for (int with_margin = 0; with_margin < 2; ++with_margin) {
      const GraspResult r = ComputeGrasps(scene.truth, table, robot, {"right", "left"}, with_margin ? GraspOptions{} : off);
      ASSERT_TRUE(r.status.ok()) << scene.name;
      for (const GraspCandidate& g : r.grasps) {
        if (!g.feasible || !g.reach || !g.reach->reachable) continue;
        const DhChain& arm = robot.FindHand(g.hand)->arm;
        ++reachable[with_margin];
        worst_error[with_margin] = std::max(worst_error[with_margin], g.reach->position_error_m);
        if (!JointsNearLimits(arm, g.reach->joints_rad, two_deg).empty()) ++near[with_margin];
        // Every joint reported, and only those, is within the margin of the limit it names.
        const double margin = with_margin ? IkOptions{}.joint_limit_margin_rad : 1e-9;
        int expected = 0;
        for (int i = 0; i < arm.NumJoints(); ++i) {
          const double q = g.reach->joints_rad[i];
          if (std::min(q - arm.links[i].min_rad, arm.links[i].max_rad - q) <= margin) ++expected;
        }
        ASSERT_EQ(static_cast<int>(g.joints_near_limit.size()), expected) << scene.name;
        for (const JointNearLimit& j : g.joints_near_limit) {
          EXPECT_EQ(j.name, arm.links[j.index].name);
          EXPECT_DOUBLE_EQ(j.value_rad, g.reach->joints_rad[j.index]);
          EXPECT_NEAR(std::abs(j.value_rad - j.limit_rad), j.margin_rad, 1e-12);
          EXPECT_LE(j.margin_rad, margin);
        }
        // The pregrasp's joints reach the pregrasp pose within the tolerance.
        ASSERT_TRUE(g.pregrasp_reach.has_value());
        const Isometry3d pre = arm.Forward(g.pregrasp_reach->joints_rad);
        const double error = (pre.translation() - g.root_from_pregrasp.translation()).norm();
        EXPECT_NEAR(error, g.pregrasp_reach->position_error_m, 1e-12);
        if (with_margin && g.pregrasp_reach->reachable) {
          ++pregrasp_reachable;
          EXPECT_LT(error, IkOptions{}.reachable_position_m);
          EXPECT_LT(RotationAngleBetween(pre.linear(), g.root_from_pregrasp.linear()), IkOptions{}.reachable_orientation_rad);
        }
      }
    }
  }
  std::cout << "table scenes: reachable hands " << reachable[0] << " -> " << reachable[1] << ", with a joint within 2 deg "
            << near[0] << " -> " << near[1] << ", worst position error " << worst_error[0] << " -> " << worst_error[1]
            << " m, pregrasp reachable " << pregrasp_reachable << "\n";
  EXPECT_GE(reachable[1], reachable[0]);
  EXPECT_LT(near[1], near[0]);
  EXPECT_LE(worst_error[1], std::max(worst_error[0], IkOptions{}.position_tolerance_m));
  // Not 8 / 10: the weight-in-grip and digits-sweep preferences choose more grasps from above, whose
  // pregrasp (7.5 cm back along x) the arm reaches less often: 15 of 20 here; pregrasp reach is not ranked.
  EXPECT_GE(pregrasp_reachable, reachable[1] * 3 / 4);
}

// CheckGrasp's checks on grasps computed on models FITTED (sq-fit's library, the scene's table as
// support plane) to generated partial views, judged against the TRUE shape: a small deterministic
// set, the six paper objects at 1 mm noise.
TEST(Grasp, GraspsOnFittedModelsPassTheChecksAgainstTheTruth) {
  const RobotDescription robot = Icub();
  int total = 0, ok = 0, ok_view = 0, ok_camera_fit = 0;
  for (const ShapeSpec& shape : PaperObjects()) {
    SceneOptions so;
    so.noise_sigma_m = 0.001;
    so.seed = 3;
    auto scene = MakeScene(shape, so);
    ASSERT_TRUE(scene.ok()) << scene.status().message();
    FitOptions fo;
    fo.support.plane = scene->table;
    auto fit = FitSuperquadric(scene->cloud, fo);
    ASSERT_TRUE(fit.ok()) << shape.name << ": " << fit.status().message();
    const GraspResult r = ComputeGrasps(fit->superquadric, scene->table, robot, {"right", "left"}, GraspOptions{});
    {
      // The chain's default: the fit is given the scene's camera (sq-fit --viewpoint auto on the
      // scene's PCD VIEWPOINT).
      FitOptions co = fo;
      co.coverage.viewpoint = scene->camera.position();
      auto camera_fit = FitSuperquadric(scene->cloud, co);
      ASSERT_TRUE(camera_fit.ok()) << shape.name << ": " << camera_fit.status().message();
      const GraspResult rc = ComputeGrasps(camera_fit->superquadric, scene->table, robot, {"right", "left"}, GraspOptions{});
      ASSERT_GE(rc.best, 0) << shape.name << ": " << rc.message;
      const GraspCandidate& gc = rc.grasps[rc.best];
      const GraspCheck cc = CheckGrasp(gc, *robot.FindHand(gc.hand), scene->truth, scene->table);
      if (cc.ok) ++ok_camera_fit;
      else
        std::cout << "not ok with the camera: " << shape.name << ": centre offset " << cc.centre_offset_m << "\n";
    }
    {
      // The same with the scene's camera as the viewpoint (GraspOptions::viewpoint.position_root).
      GraspOptions vo;
      vo.viewpoint.position_root = scene->camera.position();
      const GraspResult rv = ComputeGrasps(fit->superquadric, scene->table, robot, {"right", "left"}, vo);
      ASSERT_GE(rv.best, 0) << shape.name << ": " << rv.message;
      const GraspCandidate& gv = rv.grasps[rv.best];
      const GraspCheck cv = CheckGrasp(gv, *robot.FindHand(gv.hand), scene->truth, scene->table);
      EXPECT_TRUE(cv.above_table) << shape.name;
      if (cv.ok) ++ok_view;
    }
    ++total;
    ASSERT_GE(r.best, 0) << shape.name << ": " << r.message;
    const GraspCandidate& g = r.grasps[r.best];
    const GraspCheck c = CheckGrasp(g, *robot.FindHand(g.hand), scene->truth, scene->table);
    EXPECT_TRUE(c.above_table) << shape.name;  // the table is known exactly: this must always hold
    EXPECT_LE(g.centre_offset_m, GraspOptions{}.centring.tolerance_m + 1e-3) << shape.name;  // centred on the model
    if (c.ok) ++ok;
    else
      std::cout << "not ok: " << shape.name << ": palm outside " << c.palm_outside << ", clearance "
                << c.table_clearance_m << ", centre offset " << c.centre_offset_m << ", reachable " << c.reachable
                << "\n";
  }
  EXPECT_EQ(total, 6);
  // 5 of 6: the cereal box's fit grows its hidden depth (model centre 4 cm behind the true one), so
  // a grasp centred on the model is 5 cm off the true centroid; with the viewpoint too (the
  // cereal box fails with it as well: measured 5.5 cm off).
  EXPECT_GE(ok, 5);
  EXPECT_GE(ok_view, 5);
  // With the camera in the fit the cereal box's hidden depth is pinned: 6 of 6.
  EXPECT_EQ(ok_camera_fit, 6);
}

// GraspOptions::viewpoint.position_root: a box whose model has the error a fit of a partial view makes (the
// side the camera does not see grown by 5 cm, so the model's centre is 2.5 cm too far from the
// camera). With the camera position the palm faces the box along the viewing direction and the
// grasp passes the checks against the TRUE box; the palm normal is within the view cone.
TEST(Grasp, ViewpointMakesTheGraspRobustToTheHiddenDepth) {
  const RobotDescription robot = Icub();
  const Plane table = IcubTable();
  const Vector3d camera(-0.05, 0.0, 0.33);
  int aligned = 0;
  for (const double y : {-0.03, 0.0, 0.03}) {
    Superquadric truth;
    truth.size = Vector3d(0.035, 0.05, 0.08);
    truth.epsilon = Eigen::Vector2d(0.1, 0.1);
    truth.center = Vector3d(-0.30, y, -0.19 + 0.08);
    Superquadric model = truth;
    Vector3d d = truth.center - camera;
    d.z() = 0.0;
    d.normalize();
    model.center += 0.025 * d;  // the hidden side grown by 5 cm: the centre 2.5 cm farther
    model.size.x() += 0.025;
    GraspOptions o;
    o.viewpoint.position_root = camera;
    const GraspResult r = ComputeGrasps(model, table, robot, {"right", "left"}, o);
    ASSERT_GE(r.best, 0) << r.message;
    const GraspCandidate& g = r.grasps[r.best];
    const GraspCheck c = CheckGrasp(g, *robot.FindHand(g.hand), truth, table);
    ASSERT_TRUE(g.view_angle_rad.has_value());
    if (g.view_aligned) {
      ++aligned;
      EXPECT_LE(*g.view_angle_rad, o.viewpoint.half_angle_rad + 1e-3);
    }
    EXPECT_TRUE(c.ok) << y << ": palm outside " << c.palm_outside << ", above table " << c.above_table
                      << ", centre offset " << c.centre_offset_m << ", reachable " << c.reachable;
    EXPECT_LT(c.centre_offset_m, 0.01) << y;  // measured 1-2 mm
    // Without the viewpoint the same model gives a side grasp centred on the model, 2.5 cm off the
    // true centre across the palm: the case the option is for.
    const GraspResult plain = ComputeGrasps(model, table, robot, {"right", "left"}, GraspOptions{});
    ASSERT_GE(plain.best, 0);
    const GraspCandidate& gp = plain.grasps[plain.best];
    EXPECT_FALSE(CheckGrasp(gp, *robot.FindHand(gp.hand), truth, table).centred) << y;
    EXPECT_FALSE(gp.view_angle_rad.has_value());
  }
  EXPECT_EQ(aligned, 3);
}

// A viewing direction no hand can meet (the right hand's palm must face the body's centre line,
// -y, within 85 deg; here d = +y): the view cone is dropped and the grasp is the usual one.
TEST(Grasp, ViewpointThatNoHandCanFaceFallsBackToTheFreeGrasp) {
  const RobotDescription robot = Icub();
  const Superquadric obj = test::UprightCylinder(0.03, 0.06, Vector3d(-0.3, 0.1, -0.13));
  GraspOptions o;
  o.viewpoint.position_root = Vector3d(-0.3, -0.5, 0.3);
  const GraspResult r = ComputeGrasps(obj, IcubTable(), robot, {"right"}, o);
  ASSERT_EQ(r.best, 0) << r.message;
  const GraspCandidate& g = r.grasps[0];
  EXPECT_FALSE(g.view_aligned);
  ASSERT_TRUE(g.view_angle_rad.has_value());
  EXPECT_GT(*g.view_angle_rad, o.viewpoint.half_angle_rad);
  EXPECT_TRUE(g.feasible);
  EXPECT_TRUE(CheckGrasp(g, *robot.FindHand("right"), obj, IcubTable()).ok);
  // Bad option values are refused with the field's name.
  o.viewpoint.half_angle_rad = 0.0;
  EXPECT_NE(ComputeGrasps(obj, IcubTable(), robot, {"right"}, o).status.message().find("viewpoint.half_angle_rad"),
            std::string::npos);
  o.viewpoint.half_angle_rad = 0.5;
  o.viewpoint.position_root = Vector3d(std::nan(""), 0.0, 0.0);
  EXPECT_EQ(ComputeGrasps(obj, IcubTable(), robot, {"right"}, o).status.code(), StatusCode::kInvalidArgument);
}

TEST(Grasp, StretchesTheHandEllipsoidForLongObjects) {
  const RobotDescription robot = Icub();
  const Superquadric tall = test::UprightCylinder(0.03, 0.09, Vector3d(-0.3, 0.1, -0.1));
  GraspResult r = ComputeGrasps(tall, IcubTable(), robot, {"right"}, GraspOptions{});
  ASSERT_EQ(r.grasps.size(), 1u);
  EXPECT_TRUE(r.grasps[0].stretched);
  // The bottle's largest semi-axis less the table margin (0.01 m in the robot file).
  EXPECT_NEAR(r.grasps[0].hand_ellipsoid.size.y(), 0.08, 1e-12);
  // The stretched axis lines up with the bottle's (vertical) axis.
  EXPECT_GT(std::abs(r.grasps[0].hand_ellipsoid.rotation.col(1).z()), 0.9);
  GraspOptions no_stretch;
  no_stretch.hand.stretch_for_lifting = false;
  r = ComputeGrasps(tall, IcubTable(), robot, {"right"}, no_stretch);
  EXPECT_FALSE(r.grasps[0].stretched);
  EXPECT_NEAR(r.grasps[0].hand_ellipsoid.size.y(), 0.06, 1e-12);
}

TEST(Grasp, SuperquadricWidthIsTwiceTheSupportFunction) {
  Superquadric e;
  e.size = Vector3d(0.02, 0.05, 0.03);
  e.rotation = RotationFromRpy(Vector3d(0.3, -0.4, 1.1));
  const Vector3d u = Vector3d(1.0, -2.0, 0.5).normalized();
  // An ellipsoid's support along u: |diag(a) R^T u|.
  EXPECT_NEAR(SuperquadricWidth(e, e.rotation * u), 2.0 * e.size.cwiseProduct(u).norm(), 1e-12);
  // A near-box along an axis: its full side; along a diagonal the spread of its surface samples.
  e.epsilon = Eigen::Vector2d(0.1, 0.6);
  EXPECT_NEAR(SuperquadricWidth(e, e.rotation.col(1)), 0.10, 1e-12);
  const Vector3d d = e.rotation * u;
  double lo = 1e9, hi = -1e9;
  for (const Vector3d& p : SampleSurfaceUniform(e, 20000, 5)) lo = std::min(lo, d.dot(p)), hi = std::max(hi, d.dot(p));
  EXPECT_GE(SuperquadricWidth(e, d), hi - lo - 1e-9);
  EXPECT_NEAR(SuperquadricWidth(e, d), hi - lo, 0.001);
}

// A cereal box (4 x 19 x 12 cm) standing on the table: only its 4 cm side fits the hand, and the
// chosen grasp closes across it, measured on the model's surface, whichever way the box is turned:
// along the robot file's closing axis (hand x, within max_aperture_m less the margin), and without
// the closing span along the palm normal (within the aperture). H alone (no table_points): across
// the thin side of a 12 cm high box the hand's 0.2 m span of open digits would point at the table
// (Grasp.TablePointsStayAboveTheTable).
TEST(Grasp, ClosesAcrossAWidthWithinTheClosingSpanOrTheAperture) {
  RobotDescription robot = Icub();
  for (auto& h : robot.hands) h.table_points_hand.clear();
  GraspOptions no_span;
  no_span.hand.closing_span = false;
  for (const bool span : {true, false}) {
    for (double yaw : {0.0, 0.6, -0.5, 1.57}) {
      Superquadric box;
      box.size = Vector3d(0.02, 0.095, 0.06);
      box.epsilon = Eigen::Vector2d(0.1, 0.1);
      box.rotation = RotationFromRpy(Vector3d(0.0, 0.0, yaw));
      box.center = Vector3d(-0.3, 0.05, -0.19 + 0.06);
      const GraspResult r = ComputeGrasps(box, IcubTable(), robot, {"right", "left"}, span ? GraspOptions{} : no_span);
      ASSERT_GE(r.best, 0) << yaw << ": " << r.message;
      const GraspCandidate& g = r.grasps[r.best];
      ASSERT_TRUE(g.feasible && g.reach && g.reach->reachable) << yaw;
      const HandDescription& hand = *robot.FindHand(g.hand);
      const Vector3d n = g.root_from_hand.linear() * (span ? hand.closing_axis_hand : hand.palm_normal_hand);
      // The closing width: of the surface within the grip box's span across the palm (y +-0.023 m)
      // and along the palm normal (0..0.074 m; robot/icub.yaml hand_model).
      const Vector3d across = g.root_from_hand.linear() * hand.palm_normal_hand.cross(Vector3d::UnitX());
      const Vector3d normal = g.root_from_hand.linear() * hand.palm_normal_hand;
      double lo = 1e9, hi = -1e9;
      for (const Vector3d& p : SampleSurfaceUniform(box, 4000, 3)) {
        const Vector3d d = p - g.root_from_hand.translation();
        if (span && (std::abs(across.dot(d)) > 0.023 || normal.dot(d) < 0.0 || normal.dot(d) > 0.074)) continue;
        lo = std::min(lo, n.dot(p)), hi = std::max(hi, n.dot(p));
      }
      EXPECT_LE(hi - lo, span ? 0.11 : 0.09) << yaw;
      EXPECT_NEAR(span ? g.measures.closing_width_m : g.measures.width_m, hi - lo, 0.003) << yaw;
      EXPECT_NEAR(g.max_aperture_m, 0.12, 1e-12);
      EXPECT_NEAR(g.closing_span_m, span ? 0.11 : 0.0, 1e-12);
      EXPECT_LT((g.closing_axis_root - g.root_from_hand.linear().col(0)).norm(), 1e-12);
    }
  }
}

// sq-fit's model of a YCB gelatin box standing on its end (8.8 x 6.9 x 2.8 cm; the chain's scene
// YcbGelatinBox/2): without the pregrasp preference the chosen grasp's open hand at the pregrasp
// passes within 3 mm of the model (the true box, 2-3 mm larger, is penetrated: sq-eval simulate's
// start_penetrates_object); with it every hand's open hand keeps the 8 mm there.
TEST(Grasp, PregraspOpenHandClearsTheModel) {
  const RobotDescription robot = Icub();
  Superquadric box;
  box.size = Vector3d(0.044211170805930504, 0.03450169710155495, 0.014200423019097087);
  box.epsilon = Eigen::Vector2d(0.1, 0.1);
  box.rotation << 0.004883426779771606, -0.960609091471275, 0.2778602625882627, 0.00032389817599085945,
      0.27786508072111876, 0.9606200560085231, -0.9999880235447115, -0.004601119274465043, 0.001668073308924694;
  box.rotation = NearestRotation(box.rotation);
  box.center = Vector3d(-0.2862086141955358, 0.026227780999388176, -0.14553087038167323);
  const Plane table{Vector3d(0.00045027849836556515, -0.0016868381494906505, 0.9999984759120042).normalized(),
                    0.19005102406328325};
  GraspOptions off;
  off.hand.pregrasp_clearance_m = -1.0;
  const GraspResult before = ComputeGrasps(box, table, robot, {"right", "left"}, off);
  ASSERT_GE(before.best, 0) << before.message;
  EXPECT_LT(before.grasps[before.best].measures.pregrasp_clearance_m, 0.005);
  const GraspResult r = ComputeGrasps(box, table, robot, {"right", "left"}, GraspOptions{});
  ASSERT_GE(r.best, 0) << r.message;
  for (const GraspCandidate& g : r.grasps) {
    ASSERT_TRUE(g.feasible && g.reach && g.reach->reachable) << g.hand;
    EXPECT_GE(g.measures.pregrasp_clearance_m, 0.008) << g.hand;
    EXPECT_LE(g.measures.closing_width_m, g.closing_span_m) << g.hand;
    // The open digits' tips at the pregrasp, outside the model and above the table.
    for (const Vector3d& tip : robot.FindHand(g.hand)->table_points_hand) {
      const Vector3d p = g.root_from_pregrasp * tip;
      EXPECT_GT(InsideOutside(box, p), 1.0) << g.hand;
      EXPECT_GE(table.SignedDistance(p), 0.008) << g.hand;
    }
  }
}

// sq-fit's model of the chain's scene YcbGelatinBox/5 (the box standing, 2.9 x 8.9 x 6.9 cm): the
// right hand's first reachable start, clear at the pregrasp and within the span, is 0.103 m wide
// along the palm normal, over the aperture (0.09 m); the starts go on, none of the right hand's is
// within it, and the choice takes the lowest-cost one, 0.094 m wide (the one sq-eval simulate lifts).
TEST(Grasp, StartsGoOnPastAStartOutsideTheAperture) {
  const RobotDescription robot = Icub();
  Superquadric box;
  box.size = Vector3d(0.014387422682390346, 0.04444869867432794, 0.03461590545491341);
  box.epsilon = Eigen::Vector2d(0.1, 0.2508219076345787);
  box.rotation << 0.7799416778740105, -0.005402129239955478, -0.6258288872485424, 0.6257955440650761,
      -0.006723463279912412, 0.7799581604610721, -0.008421172327492668, -0.9999628053288778, -0.0018632808248312815;
  box.rotation = NearestRotation(box.rotation);
  box.center = Vector3d(-0.3152397741186018, -0.003576009800924178, -0.14543936564386306);
  const Plane table{Vector3d(7.425976875774498e-05, 0.00011604604404879569, 0.9999999905094011).normalized(),
                    0.18999729870244997};
  const GraspResult r = ComputeGrasps(box, table, robot, {"right", "left"}, GraspOptions{});
  ASSERT_GE(r.best, 0) << r.message;
  const GraspCandidate& right = r.grasps[0];
  EXPECT_EQ(right.starts_tried, 8);
  EXPECT_NEAR(right.measures.width_m, 0.094, 0.002);
  for (const GraspCandidate& g : r.grasps) {
    ASSERT_TRUE(g.feasible && g.reach && g.reach->reachable) << g.hand;
    EXPECT_LE(g.measures.closing_width_m, g.closing_span_m) << g.hand;
  }
  // Stopping at the first reachable start that meets all but the aperture keeps the 0.103 m one.
  GraspOptions first;
  first.hand.aperture_m = 0.0;
  const GraspResult f = ComputeGrasps(box, table, robot, {"right"}, first);
  ASSERT_GE(f.best, 0) << f.message;
  EXPECT_EQ(f.grasps[0].starts_tried, 1);
  EXPECT_NEAR(f.grasps[0].measures.width_m, 0.103, 0.002);
}

// sq-fit's model of the cereal box standing on its 19 x 6 cm end (true 0.19 x 0.06 x 0.24 m; the
// chain's scene cereal_box/5): without the weight-in-grip preference the chosen grasp holds the box
// by its narrow side with the model's centre 0.11 m out along the palm normal, beyond the digits'
// 0.074 m (sq-eval simulate: it slips); with it the chosen hand holds it from above, gravity's line
// through the centre crossing the grip box of the robot file's hand_model.
TEST(Grasp, WeightOfTheObjectWithinTheGrip) {
  const RobotDescription robot = Icub();
  Superquadric box;
  box.size = Vector3d(0.1193874026501303, 0.094535915016847, 0.029096017020869943);
  box.epsilon = Eigen::Vector2d(0.13346793194591927, 0.1);
  box.rotation << -0.002450376795261222, -0.05530963607713779, -0.9984662437010958, 0.006916885871175591,
      -0.9984462932646648, 0.055291555918567936, -0.9999730758092472, -0.006770791908305124, 0.0028291400686521473;
  box.rotation = NearestRotation(box.rotation);
  box.center = Vector3d(-0.3172787361377993, -0.00529916389568701, -0.06982895618134011);
  const Plane table{Vector3d(0.0021539041723767, 0.00011990561297516699, 0.9999976731570229).normalized(),
                    0.19038617567869165};
  // Where gravity's line through the centre crosses the grip box (palm frame: x, n x x, n; the
  // box from robot/icub.yaml: bases at x = +-0.037, y = +-0.016 plus radii 0.007, reach 0.007 + 0.067).
  auto crosses_grip = [&](const GraspCandidate& g) {
    const HandDescription& hand = *robot.FindHand(g.hand);
    Matrix3d palm;
    palm << Vector3d::UnitX(), hand.palm_normal_hand.cross(Vector3d::UnitX()), hand.palm_normal_hand;
    const Matrix3d from_root = (g.root_from_hand.linear() * palm).transpose();
    for (double s = -0.3; s <= 0.3; s += 1e-4) {
      const Vector3d q = from_root * (box.center + s * table.normal - g.root_from_hand.translation());
      if (std::abs(q.x()) <= 0.037 && std::abs(q.y()) <= 0.023 && q.z() >= 0.0 && q.z() <= 0.074) return true;
    }
    return false;
  };
  GraspOptions off;
  off.hand.weight_in_grip = false;
  const GraspResult before = ComputeGrasps(box, table, robot, {"right", "left"}, off);
  ASSERT_GE(before.best, 0) << before.message;
  const GraspCandidate& b = before.grasps[before.best];
  EXPECT_FALSE(b.measures.weight_in_grip.has_value());
  const Vector3d nb = b.root_from_hand.linear() * robot.FindHand(b.hand)->palm_normal_hand;
  EXPECT_GT(nb.dot(box.center - b.root_from_hand.translation()), 0.1);
  EXPECT_LT(std::abs(nb.dot(table.normal)), 0.2);  // the palm normal across gravity: held by its side
  EXPECT_FALSE(crosses_grip(b));
  const GraspResult r = ComputeGrasps(box, table, robot, {"right", "left"}, GraspOptions{});
  ASSERT_GE(r.best, 0) << r.message;
  const GraspCandidate& g = r.grasps[r.best];
  ASSERT_TRUE(g.feasible && g.reach && g.reach->reachable);
  ASSERT_TRUE(g.measures.weight_in_grip.has_value());
  EXPECT_TRUE(*g.measures.weight_in_grip);
  EXPECT_TRUE(crosses_grip(g));
  EXPECT_LE(g.measures.closing_width_m, g.closing_span_m);
  const Vector3d n = g.root_from_hand.linear() * robot.FindHand(g.hand)->palm_normal_hand;
  EXPECT_LT(n.dot(table.normal), -0.98);  // the palm faces down onto the box's top
}

// sq-fit's model of the cereal box standing on its 19 x 6 cm end, 8 cm thick where the truth is 6
// (the chain's scene cereal_box/8). Held from above, the cones tilt the palm 5-8 degrees, which puts
// the box's 0.24 m height into the whole model's width along the closing axis (above the 0.11 m
// span); the digits close on the part within the grip box, which fits: the chosen grasp closes
// across it, measured here on 20,000 surface samples.
TEST(Grasp, ClosingWidthIsThePartWithinTheGrip) {
  const RobotDescription robot = Icub();
  Superquadric box;
  box.size = Vector3d(0.04079882709926106, 0.11983218331595291, 0.09403327800079969);
  box.epsilon = Eigen::Vector2d(0.10522429949767745, 0.10811406895857587);
  box.rotation << 0.7814384132140582, -0.002718801480974198, -0.6239764534595857, 0.6239823180276302,
      0.002971445842185727, 0.7814328104824324, -0.0002704484441671986, -0.9999918892811652, 0.004018485974224384;
  box.rotation = NearestRotation(box.rotation);
  box.center = Vector3d(-0.2804065580409966, -0.010565278212503058, -0.06980395358477326);
  const Plane table{Vector3d(0.0011295868211499394, 0.00023228341671912021, 0.9999993350387928).normalized(),
                    0.1901971233064894};
  const GraspResult r = ComputeGrasps(box, table, robot, {"right", "left"}, GraspOptions{});
  ASSERT_GE(r.best, 0) << r.message;
  const GraspCandidate& g = r.grasps[r.best];
  ASSERT_TRUE(g.feasible && g.reach && g.reach->reachable);
  EXPECT_LE(g.measures.closing_width_m, g.closing_span_m);
  EXPECT_GT(SuperquadricWidth(box, g.closing_axis_root), 0.11);
  const HandDescription& hand = *robot.FindHand(g.hand);
  Matrix3d palm;
  palm << Vector3d::UnitX(), hand.palm_normal_hand.cross(Vector3d::UnitX()), hand.palm_normal_hand;
  const Matrix3d from_root = (g.root_from_hand.linear() * palm).transpose();
  double lo = 1e9, hi = -1e9;
  for (const Vector3d& p : SampleSurfaceUniform(box, 20000, 5)) {
    const Vector3d q = from_root * (p - g.root_from_hand.translation());
    if (std::abs(q.y()) > 0.023 || q.z() < 0.0 || q.z() > 0.074) continue;
    lo = std::min(lo, q.x()), hi = std::max(hi, q.x());
  }
  EXPECT_NEAR(g.measures.closing_width_m, hi - lo, 0.004);
  EXPECT_LT(hi - lo, 0.11);
}

// The robot file's table_points (the open digits' tips) stay table.margin_m above the table on the
// chosen grasps of a low box and a ball, each hand.
TEST(Grasp, TablePointsStayAboveTheTable) {
  const RobotDescription robot = Icub();
  ASSERT_EQ(robot.FindHand("right")->table_points_hand.size(), 4u);
  Superquadric box;
  box.size = Vector3d(0.02, 0.095, 0.06);
  box.epsilon = Eigen::Vector2d(0.1, 0.1);
  box.rotation = RotationFromRpy(Vector3d(0.0, 0.0, 0.6));
  box.center = Vector3d(-0.3, 0.05, -0.19 + 0.06);
  Superquadric ball;
  ball.size = Vector3d(0.035, 0.035, 0.035);
  ball.center = Vector3d(-0.31, -0.01, -0.19 + 0.035);
  for (const Superquadric& object : {box, ball})
    for (const char* hand : {"right", "left"}) {
      const GraspResult r = ComputeGrasps(object, IcubTable(), robot, {hand}, GraspOptions{});
      ASSERT_GE(r.best, 0) << hand << ": " << r.message;
      const GraspCandidate& g = r.grasps[r.best];
      ASSERT_TRUE(g.feasible) << hand;
      for (const Vector3d& p : robot.FindHand(hand)->table_points_hand)
        EXPECT_GE(IcubTable().SignedDistance(g.root_from_hand * p), robot.table_margin_m - 1e-5) << hand;
    }
}

TEST(Grasp, TiltedTableIsClearedAtEverySampledPoint) {
  const RobotDescription robot = Icub();
  Plane tilted{Vector3d(0.25, -0.2, 1.0).normalized(), 0.0};
  Superquadric box;
  box.size = Vector3d(0.04, 0.03, 0.05);
  box.epsilon = Eigen::Vector2d(0.2, 0.2);
  box.center = Vector3d(-0.3, 0.05, -0.1);
  box.rotation = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), tilted.normal).toRotationMatrix();
  tilted.offset = -tilted.normal.dot(box.center) + 0.05;  // the box stands on the tilted plane
  const GraspResult r = ComputeGrasps(box, tilted, robot, {"right", "left"}, GraspOptions{});
  ASSERT_GE(r.best, 0) << r.message;
  const GraspCandidate& g = r.grasps[r.best];
  for (const Vector3d& p : g.points_root) EXPECT_GE(tilted.SignedDistance(p), 0.01 - 1e-4);
}

TEST(Grasp, ObstaclesAreAvoided) {
  const RobotDescription robot = Icub();
  const Superquadric obj = test::UprightCylinder(0.03, 0.06, Vector3d(-0.3, 0.1, -0.13));
  const GraspResult free = ComputeGrasps(obj, IcubTable(), robot, {"right"}, GraspOptions{});
  ASSERT_GE(free.best, 0);
  // A wall-like obstacle where the free grasp put the hand ellipsoid's far side.
  Superquadric wall;
  wall.size = Vector3d(0.04, 0.01, 0.08);
  wall.epsilon = Eigen::Vector2d(0.2, 0.2);
  const Vector3d n = free.grasps[0].root_from_hand.linear() * robot.FindHand("right")->palm_normal_hand;
  wall.center = free.grasps[0].root_from_hand.translation() - 0.03 * n;
  wall.rotation = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitY(), n).toRotationMatrix();
  GraspOptions o;
  o.obstacles = {wall};
  const GraspResult r = ComputeGrasps(obj, IcubTable(), robot, {"right"}, o);
  const GraspCandidate& g = r.grasps[0];
  if (g.feasible) {
    EXPECT_GE(g.obstacle_value, -1e-4);
    for (const Vector3d& p : g.points_root) EXPECT_GE(InsideOutside(wall, p), 1.0 - 1e-3);
  }
  EXPECT_GT((g.root_from_hand.translation() - free.grasps[0].root_from_hand.translation()).norm(), 0.005);
}

TEST(Grasp, BadInputsAreReported) {
  const RobotDescription robot = Icub();
  Superquadric obj;
  obj.size = Vector3d(0.03, 0.03, 0.05);
  obj.center = Vector3d(-0.3, 0.1, -0.13);
  // No plane although the robot needs one.
  GraspResult r = ComputeGrasps(obj, std::nullopt, robot, {"right"}, GraspOptions{});
  EXPECT_EQ(r.status.code(), StatusCode::kInvalidInput);
  EXPECT_NE(r.status.message().find("no support plane"), std::string::npos);
  // Far outside the workspace (wrong frame).
  Superquadric far = obj;
  far.center = Vector3d(2.0, 0.0, 1.0);
  r = ComputeGrasps(far, IcubTable(), robot, {"right"}, GraspOptions{});
  EXPECT_EQ(r.status.code(), StatusCode::kInvalidInput);
  EXPECT_NE(r.status.message().find("outside every hand's workspace"), std::string::npos);
  // Unknown hand.
  r = ComputeGrasps(obj, IcubTable(), robot, {"middle"}, GraspOptions{});
  EXPECT_EQ(r.status.code(), StatusCode::kInvalidArgument);
  // Infeasible: the table lifted above the top of every hand's workspace.
  const Plane high{Vector3d::UnitZ(), -0.25};  // z > 0.25: above the workspace (palm z <= 0.2)
  Superquadric above = obj;
  above.center = Vector3d(-0.3, 0.1, 0.3);
  r = ComputeGrasps(above, high, robot, {"right", "left"}, GraspOptions{});
  EXPECT_EQ(r.status.code(), StatusCode::kInfeasible) << r.status.message();
  EXPECT_EQ(r.best, -1);
  EXPECT_EQ(r.grasps.size(), 2u);
}

TEST(Grasp, ClosingTableFractionFollowsTheDigitsSweep) {
  const RobotDescription robot = Icub();
  const HandDescription* hand = robot.FindHand("right");
  ASSERT_TRUE(hand && hand->model);
  const Plane table;  // z = 0, normal up
  // The right hand level, palm down (x along root x, palm normal -z), 53 mm above the table.
  Isometry3d pose = Isometry3d::Identity();
  pose.linear() << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  pose.translation() = Vector3d(0, 0, 0.053);
  const Superquadric far = test::AxisAlignedBox(Vector3d(0.01, 0.01, 0.01), Vector3d(1, 1, 1));
  // The middle finger (base 7 mm below the palm; 27, 22, 18 mm; radius 7 mm), each joint at s x 90
  // deg: its tip at 7 + 27 sin a + 22 sin 2a + 18 sin 3a mm below the palm, 42.8 mm at s = 0.2 (3.2 mm
  // of clearance left) and 49.5 mm at s = 0.25 (within its radius of the table).
  EXPECT_DOUBLE_EQ(ClosingTableFraction(far, table, *hand, pose), 0.25);
  // High above the table, or without one: the digits close without touching it.
  pose.translation().z() = 0.3;
  EXPECT_DOUBLE_EQ(ClosingTableFraction(far, table, *hand, pose), 1.0);
  pose.translation().z() = 0.053;
  EXPECT_DOUBLE_EQ(ClosingTableFraction(far, std::nullopt, *hand, pose), 1.0);
  // A slab under the palm, 4 mm below the open digits: every digit touches it first and stops.
  const Superquadric slab = test::AxisAlignedBox(Vector3d(0.15, 0.15, 0.0175), Vector3d(0, 0, 0.0175));
  EXPECT_DOUBLE_EQ(ClosingTableFraction(slab, table, *hand, pose), 1.0);
  // Fingers pointing 17 deg down at the same height: their tips meet the table almost at once.
  pose.linear() = pose.linear() * Eigen::AngleAxisd(-0.3, Vector3d::UnitY()).toRotationMatrix();
  ASSERT_LT((pose.linear() * Vector3d::UnitX()).z(), -0.29);
  EXPECT_LE(ClosingTableFraction(far, table, *hand, pose), 0.05);
}

}  // namespace
}  // namespace sq::grasp_test
