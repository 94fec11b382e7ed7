// Scores against the truth, on hand-made cases whose answers are known: a wrong formula fails them.
#include <gtest/gtest.h>

#include <cmath>

#include "sq/eval/score.h"

namespace sq::eval_score_test {
namespace {

Superquadric Make(const Vector3d& size, double e1, double e2, const Vector3d& center = Vector3d::Zero(),
                  const Matrix3d& rotation = Matrix3d::Identity()) {
  Superquadric s;
  s.size = size;
  s.epsilon = Eigen::Vector2d(e1, e2);
  s.center = center;
  s.rotation = rotation;
  return s;
}

TEST(FitScore, IdenticalShapesScorePerfectly) {
  const Superquadric box = Make({0.03, 0.05, 0.08}, 0.2, 0.3, {-0.3, 0.0, -0.11});
  const FitScore s = ScoreFit(TrueShape::FromSuperquadric(box, "box"), box, {});
  EXPECT_GT(s.iou, 0.999);
  EXPECT_LT(s.chamfer_m, 0.0009);  // the sampling floor of 5k vs 20k points
  EXPECT_NEAR(s.size_error_max_m, 0.0, 1e-12);
  EXPECT_NEAR(s.center_error_m, 0.0, 1e-12);
  EXPECT_NEAR(s.axis_error_rad, 0.0, 1e-9);
}

TEST(FitScore, DisjointShapesHaveZeroIouAndTheirDistance) {
  const Superquadric a = Make({0.02, 0.02, 0.02}, 1, 1);
  const Superquadric b = Make({0.02, 0.02, 0.02}, 1, 1, {0.1, 0, 0});
  const FitScore s = ScoreFit(TrueShape::FromSuperquadric(a, "a"), b, {});
  EXPECT_EQ(s.iou, 0.0);
  EXPECT_NEAR(s.center_error_m, 0.1, 1e-12);
  EXPECT_GT(s.chamfer_m, 0.06);  // every point is at least 6 cm from the other sphere
  EXPECT_LT(s.chamfer_m, 0.1);
}

TEST(FitScore, HalfOverlappingBoxesHaveIouOneThird) {
  // Boxes 2L long shifted by L along x: intersection L, union 3L.
  const Superquadric a = Make({0.04, 0.02, 0.02}, 0.02, 0.02);
  const Superquadric b = Make({0.04, 0.02, 0.02}, 0.02, 0.02, {0.04, 0, 0});
  FitScoreOptions o;
  o.iou_samples = 100000;
  EXPECT_NEAR(ScoreFit(TrueShape::FromSuperquadric(a, "a"), b, o).iou, 1.0 / 3.0, 0.01);
  // A sphere inside a cube of the same radius: (4/3 pi) / 8.
  const Superquadric cube = Make({0.05, 0.05, 0.05}, 0.02, 0.02), ball = Make({0.05, 0.05, 0.05}, 1, 1);
  EXPECT_NEAR(ScoreFit(TrueShape::FromSuperquadric(cube, "cube"), ball, o).iou, M_PI / 6.0, 0.01);
}

TEST(FitScore, CanonicalFormUndoesAxisPermutationsAndFlips) {
  const Superquadric truth = Make({0.02, 0.04, 0.07}, 0.5, 0.5, {0.1, 0.2, 0.3});
  // The same solid, written with the axes permuted (x <- z, y <- x, z <- y) and one axis flipped.
  Matrix3d r;
  r.col(0) = Vector3d::UnitZ();
  r.col(1) = Vector3d::UnitX();
  r.col(2) = -Vector3d::UnitY();
  if (r.determinant() < 0) r.col(2) *= -1.0;
  const Superquadric fit = Make({0.07, 0.02, 0.04}, 0.5, 0.5, {0.1, 0.2, 0.3}, r);
  const FitScore s = ScoreFit(TrueShape::FromSuperquadric(truth, "t"), fit, {});
  EXPECT_NEAR(s.size_error_max_m, 0.0, 1e-12);
  EXPECT_NEAR(s.axis_error_rad, 0.0, 1e-9);
  EXPECT_NEAR((s.size_fit_m - truth.size).norm(), 0.0, 1e-12);
  // A real size error and a tilt show up.
  Superquadric worse = truth;
  worse.size.z() += 0.01;
  worse.rotation = Eigen::AngleAxisd(0.2, Vector3d::UnitX()).toRotationMatrix();
  const FitScore w = ScoreFit(TrueShape::FromSuperquadric(truth, "t"), worse, {});
  EXPECT_NEAR(w.size_error_max_m, 0.01, 1e-12);
  EXPECT_NEAR(w.axis_error_rad, 0.2, 1e-9);
}

TEST(FitScore, MeshTruthAgreesWithTheSuperquadricTruth) {
  // A nearly sharp box as truth, once as a superquadric and once as its mesh: the same scores.
  const Superquadric box = Make({0.03, 0.04, 0.05}, 0.05, 0.05, {-0.3, 0, -0.14});
  Superquadric object_frame = box;
  object_frame.center.setZero();
  Isometry3d pose = Isometry3d::Identity();
  pose.translation() = box.center;
  const TrueShape mesh_truth = TrueShape::FromMesh(MeshSuperquadric(object_frame, 32), pose, "box.ply", "box");
  const Superquadric fit = Make({0.032, 0.04, 0.05}, 0.3, 0.3, {-0.3, 0.005, -0.14});
  const FitScore a = ScoreFit(TrueShape::FromSuperquadric(box, "box"), fit, {});
  const FitScore b = ScoreFit(mesh_truth, fit, {});
  EXPECT_NEAR(a.iou, b.iou, 0.02);
  EXPECT_NEAR(a.chamfer_m, b.chamfer_m, 0.0005);
  EXPECT_NEAR(b.size_error_max_m, 0.002, 5e-4);
  EXPECT_NEAR(b.center_error_m, 0.005, 5e-4);
  EXPECT_NEAR((mesh_truth.Centroid() - box.center).norm(), 0.0, 1e-4);
}

// A right hand grasping a box from its side: palm at `palm`, palm normal along -y (towards the
// object), the hand ellipsoid (semi-axes 3 x 6 x 3 cm, long axis vertical) centred a1 = 3 cm in
// front of the palm.
HandPose SideGrasp(const Vector3d& palm) {
  HandPose h;
  h.hand = "right";
  h.position = palm;
  // Hand axes: x forward (fingers, -x root), y up (across the palm), z = x cross y (palm normal).
  h.rotation.col(0) = -Vector3d::UnitX();
  h.rotation.col(1) = Vector3d::UnitZ();
  h.rotation.col(2) = h.rotation.col(0).cross(h.rotation.col(1));  // = +y... oriented below
  const Vector3d normal = -Vector3d::UnitY();
  if (h.rotation.col(2).dot(normal) < 0) {
    h.rotation.col(0) *= -1;
    h.rotation.col(2) *= -1;
  }
  h.ellipsoid = Make({0.03, 0.06, 0.03}, 1, 1, palm + 0.03 * normal, h.rotation);
  h.reachable = true;
  return h;
}

class GraspScoreTest : public ::testing::Test {
 protected:
  // A 6 x 6 x 12 cm box 5 mm above the table z = -0.19, centre at (-0.3, 0, -0.125).
  const Superquadric box_ = Make({0.03, 0.03, 0.06}, 0.05, 0.05, {-0.3, 0.0, -0.125});
  const TrueShape truth_ = TrueShape::FromSuperquadric(box_, "box");
  const Plane table_{Vector3d::UnitZ(), 0.19};

  std::vector<std::string> Failed(const GraspCandidateScore& s) {
    std::vector<std::string> f;
    for (const auto& c : s.checks)
      if (!c.passed) f.push_back(c.name);
    return f;
  }
};

TEST_F(GraspScoreTest, ACentredHandBesideTheBoxPasses) {
  // Palm 1 cm off the box's +y face, ellipsoid centre level with the box centre.
  const GraspCandidateScore s = ScoreHand(truth_, table_, SideGrasp({-0.3, 0.04, -0.125}), {});
  EXPECT_TRUE(s.passed) << ::testing::PrintToString(Failed(s));
  EXPECT_NEAR(s.offset_m, 0.0, 1e-9);
  EXPECT_NEAR(s.offset_along_normal_m, -0.01, 1e-9);  // on the palm's side of the centroid
  EXPECT_NEAR(s.palm_surface_distance_m, 0.01, 0.002);
  EXPECT_NEAR(s.width_m, 0.06, 0.002);
  EXPECT_NEAR(s.table_clearance_m, -0.125 - 0.06 + 0.19, 0.002);  // the ellipsoid's bottom
}

TEST_F(GraspScoreTest, APalmInsideTheBoxFails) {
  const GraspCandidateScore s = ScoreHand(truth_, table_, SideGrasp({-0.3, 0.01, -0.125}), {});
  EXPECT_FALSE(s.passed);
  EXPECT_TRUE(s.palm_inside);
  EXPECT_EQ(Failed(s), std::vector<std::string>{"palm_outside"});
  EXPECT_NEAR(s.palm_surface_distance_m, -0.02, 0.002);
}

TEST_F(GraspScoreTest, OffsetAcrossThePalmFailsButAlongTheNormalDoesNot) {
  // 3 cm higher: across the palm (the palm normal is horizontal).
  const GraspCandidateScore high = ScoreHand(truth_, table_, SideGrasp({-0.3, 0.04, -0.095}), {});
  EXPECT_EQ(Failed(high), std::vector<std::string>{"centred"});
  EXPECT_NEAR(high.offset_m, 0.03, 1e-9);
  // 3 cm farther out along the normal: still centred across the palm.
  const GraspCandidateScore far = ScoreHand(truth_, table_, SideGrasp({-0.3, 0.07, -0.125}), {});
  EXPECT_TRUE(far.passed) << ::testing::PrintToString(Failed(far));
  EXPECT_NEAR(far.offset_m, 0.0, 1e-9);
}

TEST_F(GraspScoreTest, TableWidthReachabilityAndFeasibility) {
  // A hand low enough that its ellipsoid dips 1 cm under the table.
  const GraspCandidateScore low = ScoreHand(truth_, table_, SideGrasp({-0.3, 0.04, -0.14}), {});
  EXPECT_NEAR(low.table_clearance_m, -0.01, 0.002);
  EXPECT_NE(std::find(Failed(low).begin(), Failed(low).end(), "table_clearance"), Failed(low).end());
  // A table tilted by 45 degrees about the line x through (-0.3, 0, -0.19), rising towards the palm:
  // the hand that clears the level table by 5 mm now cuts it by about 9 mm (the check uses the
  // plane's normal, not the lowest z).
  const Plane tilted{Vector3d(0, -1, 1).normalized(), 0.19 / std::sqrt(2.0)};
  const GraspCandidateScore on_tilt = ScoreHand(truth_, tilted, SideGrasp({-0.3, 0.04, -0.125}), {});
  EXPECT_NEAR(on_tilt.table_clearance_m, -0.0086, 0.002);
  // Aperture narrower than the 6 cm box.
  GraspScoreOptions narrow;
  narrow.aperture_m = 0.05;
  EXPECT_EQ(Failed(ScoreHand(truth_, table_, SideGrasp({-0.3, 0.04, -0.125}), narrow)), std::vector<std::string>{"width"});
  // Reachability: not reported, reported false, or with a large IK error.
  HandPose h = SideGrasp({-0.3, 0.04, -0.125});
  h.reachable.reset();
  EXPECT_EQ(Failed(ScoreHand(truth_, table_, h, {})), std::vector<std::string>{"reachable"});
  GraspScoreOptions lenient;
  lenient.require_reachability = false;
  EXPECT_TRUE(ScoreHand(truth_, table_, h, lenient).passed);
  h.reachable = false;
  EXPECT_EQ(Failed(ScoreHand(truth_, table_, h, {})), std::vector<std::string>{"reachable"});
  h.reachable = true;
  h.position_error_m = 0.02;
  EXPECT_EQ(Failed(ScoreHand(truth_, table_, h, {})), std::vector<std::string>{"reachable"});
  h.position_error_m = 0.002;
  h.feasible = false;
  EXPECT_EQ(Failed(ScoreHand(truth_, table_, h, {})), std::vector<std::string>{"feasible"});
}

// A candidate carrying its hand's closing axis and span (sq-grasp's closing_axis, max_aperture_m):
// the width is the box's extent along that axis, held against that span, not the palm normal's
// 6 cm against --aperture.
TEST_F(GraspScoreTest, WidthAlongTheClosingAxisWhenTheCandidateCarriesIt) {
  HandPose h = SideGrasp({-0.3, 0.04, -0.125});
  h.closing_axis = Vector3d::UnitZ();  // along the box's 12 cm height
  h.max_aperture_m = 0.10;
  const GraspCandidateScore tall = ScoreHand(truth_, table_, h, {});
  EXPECT_NEAR(tall.width_m, 0.12, 0.002);
  EXPECT_EQ(Failed(tall), std::vector<std::string>{"width"});
  h.closing_axis = Vector3d::UnitX();  // across its 6 cm side
  GraspScoreOptions narrow;
  narrow.aperture_m = 0.05;  // for the palm normal only: not applied
  const GraspCandidateScore across = ScoreHand(truth_, table_, h, narrow);
  EXPECT_NEAR(across.width_m, 0.06, 0.002);
  EXPECT_TRUE(across.passed) << ::testing::PrintToString(Failed(across));
}

// With the candidate's grip box (sq-grasp's grip_box), the width along the closing axis is measured
// on the true surface within the box's cross-section only, as sq-grasp measures the model's: a hand
// closing along the box's 12 cm height over a 3 cm band of it grips a 12 cm width only when the band
// runs along the closing axis; a band beside the box finds no surface at all.
TEST_F(GraspScoreTest, WidthWithinTheGripBoxWhenTheCandidateCarriesIt) {
  HandPose h = SideGrasp({-0.3, 0.04, -0.125});
  h.closing_axis = Vector3d::UnitX();  // across the box's 6 cm side
  h.max_aperture_m = 0.045;
  EXPECT_NEAR(ScoreHand(truth_, table_, h, {}).width_m, 0.06, 0.002);  // the whole width: too wide
  // A grip box whose first axis is the closing axis, 2 mm across (y) and 15 mm along z, on a
  // cylinder of radius 3 cm about z: 6 cm wide through its axis, 2 sqrt(30^2 - y^2) mm at y.
  const Superquadric cylinder = Make({0.03, 0.03, 0.06}, 0.05, 1.0, {-0.3, 0.0, -0.125});
  const TrueShape round = TrueShape::FromSuperquadric(cylinder, "cylinder");
  GripBox box;
  box.rotation.col(0) = Vector3d::UnitX();
  box.rotation.col(1) = Vector3d::UnitY();
  box.rotation.col(2) = Vector3d::UnitZ();
  box.half_size = {0.04, 0.001, 0.0075};
  box.center = {-0.3, 0.024, -0.125};  // the slice at y = 24 mm: width 2 sqrt(30^2 - 24^2) = 36 mm
  h.grip_box = box;
  const GraspCandidateScore slice = ScoreHand(round, table_, h, {});
  EXPECT_NEAR(slice.width_m, 2.0 * std::sqrt(0.03 * 0.03 - 0.024 * 0.024), 0.004);
  EXPECT_TRUE(slice.passed) << ::testing::PrintToString(Failed(slice));
  h.grip_box->center = {-0.3, 0.1, -0.125};  // beside the object: nothing within the grip
  const GraspCandidateScore beside = ScoreHand(round, table_, h, {});
  EXPECT_TRUE(std::isinf(beside.width_m));
  EXPECT_FALSE(beside.passed);
}

// A candidate's grip_box is read as docs/sq-grasp.md writes it, and a bad one names its field.
TEST(GripBoxJson, ReadAndBadBoxesAreNamedErrors) {
  nlohmann::json c = {{"hand", "right"},
                      {"position", {0.0, 0.0, 0.0}},
                      {"rotation", {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}},
                      {"hand_ellipsoid", {{"size", {0.03, 0.06, 0.03}}, {"center", {0, 0, 0.03}},
                                          {"rotation", {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}}},
                      {"closing_axis", {1, 0, 0}},
                      {"max_aperture_m", 0.12},
                      {"grip_box", {{"center", {0, 0, 0.037}},
                                    {"rotation", {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}},
                                    {"half_size", {0.037, 0.023, 0.037}}}}};
  auto h = HandPoseFromJson(c, "grasp.json.grasps[0]");
  ASSERT_TRUE(h.ok()) << h.status().message();
  ASSERT_TRUE(h->grip_box.has_value());
  EXPECT_NEAR(h->grip_box->half_size.y(), 0.023, 1e-15);
  EXPECT_TRUE(h->grip_box->InCrossSection({0.5, 0.02, 0.07}));  // x is not a limit
  EXPECT_FALSE(h->grip_box->InCrossSection({0.0, 0.03, 0.037}));
  EXPECT_FALSE(h->grip_box->InCrossSection({0.0, 0.0, 0.08}));
  nlohmann::json flat = c;
  flat["grip_box"]["half_size"][1] = 0.0;
  auto e1 = HandPoseFromJson(flat, "grasp.json.grasps[0]");
  ASSERT_FALSE(e1.ok());
  EXPECT_NE(e1.status().message().find("grasp.json.grasps[0].grip_box.half_size"), std::string::npos)
      << e1.status().message();
  nlohmann::json skew = c;
  skew["grip_box"]["rotation"][0][0] = 2.0;
  auto e2 = HandPoseFromJson(skew, "grasp.json.grasps[0]");
  ASSERT_FALSE(e2.ok());
  EXPECT_NE(e2.status().message().find("grip_box.rotation"), std::string::npos) << e2.status().message();
}

// The hand ellipsoid's table clearance is exact: it matches the minimum over 200,000 surface
// samples (a lower bound the samples approach from above) for a tilted hand, both when the lowest
// point is on the palm side and when it is on the fingers' side (then the palm-side half is higher).
TEST_F(GraspScoreTest, EllipsoidClearanceIsExact) {
  int palm_side_lowest = 0, fingers_side_lowest = 0;
  for (const double tilt : {0.7, -0.7, 2.5}) {
    HandPose h = SideGrasp({-0.3, 0.04, -0.125});
    const Matrix3d r = Eigen::AngleAxisd(tilt, Vector3d(1, 0.3, 0).normalized()).toRotationMatrix();
    h.rotation = r * h.rotation;
    h.ellipsoid.rotation = h.rotation;
    h.ellipsoid.center = h.position + h.rotation.col(2) * 0.03;
    const GraspCandidateScore s = ScoreHand(truth_, table_, h, {});
    const Vector3d normal = (h.ellipsoid.center - h.position).normalized();
    double half = 1e300, whole = 1e300;
    for (const Vector3d& p : SampleSurfaceUniform(h.ellipsoid, 200000, 3)) {
      whole = std::min(whole, table_.SignedDistance(p));
      if ((p - h.ellipsoid.center).dot(normal) <= 0.0) half = std::min(half, table_.SignedDistance(p));
    }
    EXPECT_LE(s.whole_ellipsoid_clearance_m, whole + 1e-9) << tilt;
    EXPECT_NEAR(s.whole_ellipsoid_clearance_m, whole, 2e-4) << tilt;
    EXPECT_LE(s.table_clearance_m, half + 1e-9) << tilt;
    EXPECT_NEAR(s.table_clearance_m, half, 2e-4) << tilt;
    EXPECT_GE(s.table_clearance_m, s.whole_ellipsoid_clearance_m - 1e-12);
    (s.table_clearance_m > s.whole_ellipsoid_clearance_m + 1e-3 ? fingers_side_lowest : palm_side_lowest) += 1;
  }
  EXPECT_GE(palm_side_lowest, 1);  // both branches of the closed form are exercised
  EXPECT_GE(fingers_side_lowest, 1);
}

TEST_F(GraspScoreTest, DocumentsAreReadAsDesignMdSaysAndBadOnesAreErrors) {
  const HandPose h = SideGrasp({-0.3, 0.04, -0.125});
  auto array = [](const auto& m) {
    nlohmann::json a = nlohmann::json::array();
    for (int r = 0; r < m.rows(); ++r) {
      if (m.cols() == 1) {
        a.push_back(m(r));
        continue;
      }
      nlohmann::json row = nlohmann::json::array();
      for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
      a.push_back(row);
    }
    return a;
  };
  nlohmann::json candidate = {
      {"hand", "right"},
      {"position", array(h.position)},
      {"rotation", array(h.rotation)},
      {"hand_ellipsoid", {{"size", array(h.ellipsoid.size)}, {"center", array(h.ellipsoid.center)},
                          {"rotation", array(h.ellipsoid.rotation)}}},
      {"cost", 0.1}, {"status", "ok"}, {"time_ms", 3.5}, {"feasible", true},
      {"reachability", {{"reachable", true}, {"position_error_m", 0.001}, {"orientation_error_rad", 0.01}}}};
  nlohmann::json doc = {{"best", 1}, {"grasps", {candidate, candidate}}};
  doc["grasps"][0]["hand"] = "left";
  doc["grasps"][0]["position"][2] = -0.095;  // the left one is 3 cm too high
  doc["grasps"][0]["hand_ellipsoid"]["center"][2] = -0.095;
  auto s = ScoreGraspDocument(truth_, table_, doc, {}, "grasp.json");
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(s->best, 1);
  EXPECT_TRUE(s->passed);
  EXPECT_FALSE(s->candidates[0].passed);
  EXPECT_NEAR(s->candidates[1].time_ms, 3.5, 1e-12);
  doc["best"] = 0;
  EXPECT_FALSE(ScoreGraspDocument(truth_, table_, doc, {}, "grasp.json")->passed);
  // An infeasible candidate without a pose is a failed candidate, not bad input.
  nlohmann::json infeasible = {{"best", -1}, {"grasps", {{{"hand", "left"}, {"feasible", false}, {"time_ms", 7.0}}}}};
  auto none = ScoreGraspDocument(truth_, table_, infeasible, {}, "grasp.json");
  ASSERT_TRUE(none.ok()) << none.status().message();
  EXPECT_FALSE(none->passed);
  EXPECT_FALSE(none->candidates[0].passed);
  doc["grasps"][1].erase("hand_ellipsoid");
  auto bad = ScoreGraspDocument(truth_, table_, doc, {}, "grasp.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("grasp.json.grasps[1].hand_ellipsoid"), std::string::npos)
      << bad.status().message();
}

}  // namespace
}  // namespace sq::eval_score_test
