#include <gtest/gtest.h>

#include <string>

#include "sq/grasp/robot.h"
#include "test_support.h"

namespace sq::robot_test {
namespace {

std::string IcubText() { return test::ReadText(test::IcubYamlPath()); }

// Replaces the first occurrence of `from` in the iCub file.
std::string Edited(const std::string& from, const std::string& to) {
  std::string text = IcubText();
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(RobotYaml, IcubFileLoads) {
  auto robot = ReadRobotFile(test::IcubYamlPath());
  ASSERT_TRUE(robot.ok()) << robot.status().message();
  EXPECT_EQ(robot->name, "icub");
  ASSERT_EQ(robot->hands.size(), 2u);
  const HandDescription* right = robot->FindHand("right");
  const HandDescription* left = robot->FindHand("left");
  ASSERT_TRUE(right && left);
  EXPECT_NEAR(right->ellipsoid_size_m.x(), 0.03, 1e-12);
  EXPECT_NEAR(right->ellipsoid_size_m.y(), 0.06, 1e-12);
  EXPECT_NEAR(right->ellipsoid_center_hand.z(), 0.03, 1e-12);
  EXPECT_NEAR(left->ellipsoid_center_hand.z(), -0.03, 1e-12);
  EXPECT_NEAR(right->palm_normal_hand.z(), 1.0, 1e-12);
  EXPECT_NEAR(left->palm_normal_hand.z(), -1.0, 1e-12);
  EXPECT_EQ(right->stretch_axis, 1);
  EXPECT_EQ(right->num_points, 32);
  EXPECT_EQ(right->arm.NumJoints(), 10);
  EXPECT_EQ(right->arm.links[3].name, "shoulder_pitch");
  EXPECT_NEAR(right->arm.links[5].d_m, -0.15228, 1e-12);
  EXPECT_NEAR(left->arm.links[5].d_m, 0.15228, 1e-12);
  EXPECT_NEAR(right->arm.links[2].offset_rad, -105.0 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(right->arm.links[4].max_rad, 160.8 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(right->pregrasp_offset_hand.x(), -0.075, 1e-12);
  EXPECT_NEAR(right->pregrasp_offset_hand.z(), -0.015, 1e-12);
  EXPECT_NEAR(left->pregrasp_offset_hand.z(), 0.015, 1e-12);
  ASSERT_EQ(right->cones.size(), 2u);
  EXPECT_NEAR(right->cones[0].direction_root.norm(), 1.0, 1e-12);
  ASSERT_TRUE(robot->table_root.has_value());
  EXPECT_NEAR(robot->table_root->SignedDistance(Vector3d(0, 0, -0.19)), 0.0, 1e-12);
  EXPECT_NEAR(robot->table_margin_m, 0.01, 1e-12);
  EXPECT_FALSE(robot->root_from_camera.has_value());
}

// The closing span: declared for both iCub hands (x, 0.12 m) and the parallel jaw (x, 0.085 m);
// one key without the other, a bad axis or a width <= 0 is named.
TEST(RobotYaml, ClosingAxisAndSpan) {
  auto robot = ReadRobotFile(test::IcubYamlPath());
  ASSERT_TRUE(robot.ok()) << robot.status().message();
  for (const HandDescription& h : robot->hands) {
    EXPECT_NEAR(h.closing_axis_hand.x(), 1.0, 1e-12) << h.name;
    EXPECT_NEAR(h.max_aperture_m, 0.12, 1e-12) << h.name;
  }
  auto jaw = ReadRobotFile(std::string(SQ_SOURCE_DIR) + "/robot/parallel_jaw.yaml");
  ASSERT_TRUE(jaw.ok()) << jaw.status().message();
  EXPECT_NEAR(jaw->hands[0].closing_axis_hand.x(), 1.0, 1e-12);
  EXPECT_NEAR(jaw->hands[0].max_aperture_m, 0.085, 1e-12);
  const std::string from = "    closing_axis: x\n    max_aperture_m: 0.12\n";
  auto no_axis = ParseRobotYaml(Edited(from, "    max_aperture_m: 0.12\n"), "r.yaml");
  ASSERT_FALSE(no_axis.ok());
  EXPECT_EQ(no_axis.status().message(), "r.yaml: hands.right.closing_axis: missing");
  auto bad_axis = ParseRobotYaml(Edited(from, "    closing_axis: w\n    max_aperture_m: 0.12\n"), "r.yaml");
  ASSERT_FALSE(bad_axis.ok());
  EXPECT_NE(bad_axis.status().message().find("r.yaml: hands.right.closing_axis: expected one of"), std::string::npos)
      << bad_axis.status().message();
  auto zero = ParseRobotYaml(Edited(from, "    closing_axis: x\n    max_aperture_m: 0\n"), "r.yaml");
  ASSERT_FALSE(zero.ok());
  EXPECT_EQ(zero.status().message(), "r.yaml: hands.right.max_aperture_m: expected a width > 0 [m]");
  auto none = ParseRobotYaml(Edited(from, ""), "r.yaml");
  ASSERT_TRUE(none.ok()) << none.status().message();
  EXPECT_EQ(none->FindHand("right")->max_aperture_m, 0.0);
}

// The grip box from hand_model's digits: the iCub's bases at x = +-0.037 and y = +-0.016 with radii
// 0.007, its longest digit (middle) reaching 0.007 + 0.067 m; the parallel jaw's jaws at +-0.0475,
// half width 0.011, 0.05 m long along the normal. A file without hand_model has none.
TEST(RobotYaml, GripBoxFromTheHandModel) {
  auto robot = ReadRobotFile(test::IcubYamlPath());
  ASSERT_TRUE(robot.ok()) << robot.status().message();
  for (const HandDescription& h : robot->hands) {
    ASSERT_TRUE(h.has_grip) << h.name;
    EXPECT_LT((h.grip_min_palm - Vector3d(-0.037, -0.023, 0.0)).norm(), 1e-12) << h.name;
    EXPECT_LT((h.grip_max_palm - Vector3d(0.037, 0.023, 0.074)).norm(), 1e-12) << h.name;
  }
  auto jaw = ReadRobotFile(std::string(SQ_SOURCE_DIR) + "/robot/parallel_jaw.yaml");
  ASSERT_TRUE(jaw.ok()) << jaw.status().message();
  ASSERT_TRUE(jaw->hands[0].has_grip);
  EXPECT_LT((jaw->hands[0].grip_min_palm - Vector3d(-0.0475, -0.011, 0.0)).norm(), 1e-12);
  EXPECT_LT((jaw->hands[0].grip_max_palm - Vector3d(0.0475, 0.011, 0.05)).norm(), 1e-12);
  std::string text = IcubText();
  while (text.find("    hand_model:") != std::string::npos) {
    const auto at = text.find("    hand_model:");
    const auto end = text.find("    arm:", at);
    ASSERT_NE(end, std::string::npos);
    text.erase(at, end - at);
  }
  auto none = ParseRobotYaml(text, "r.yaml");
  ASSERT_TRUE(none.ok()) << none.status().message();
  EXPECT_FALSE(none->FindHand("right")->has_grip);
  auto bad = ParseRobotYaml(Edited("phalanges: [0.025, 0.02, 0.018], radius: 0.007", "phalanges: [a], radius: 0.007"),
                            "r.yaml");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("r.yaml: hands.right.hand_model.digits[0].phalanges"), std::string::npos)
      << bad.status().message();
}

TEST(RobotYaml, WrongSizeNamesTheFieldPath) {
  auto robot = ParseRobotYaml(Edited("size: [0.03, 0.06, 0.03]", "size: [0.03, 0.06]"), "robot/icub.yaml");
  ASSERT_FALSE(robot.ok());
  EXPECT_EQ(robot.status().code(), StatusCode::kInvalidInput);
  EXPECT_EQ(robot.status().message(), "robot/icub.yaml: hands.right.ellipsoid.size: expected 3 numbers");
}

TEST(RobotYaml, MissingFieldIsNamed) {
  auto robot = ParseRobotYaml(Edited("    points: 32", "    pointz: 32"), "x.yaml");
  ASSERT_FALSE(robot.ok());
  EXPECT_EQ(robot.status().message(), "x.yaml: hands.right.points: missing");
}

TEST(RobotYaml, BadValuesAreNamed) {
  struct Case {
    std::string from, to, expected;
  };
  const std::vector<Case> cases = {
      {"points: 32", "points: 2.5", "hands.right.points: expected an integer in [3, 10000]"},
      {"{axis: x, direction", "{axis: w, direction", "hands.right.approach_cones[0].axis: expected one of"},
      {"min_deg: 5.5,   max_deg: 106", "min_deg: 107,   max_deg: 106",
       "hands.right.arm.joints[6]: min_deg must not exceed max_deg"},
      {"a: 0.032,", "a: abc,", "hands.right.arm.joints[0].a: expected a finite number, got 'abc'"},
      {"plane: [0, 0, 1, 0.19]", "plane: [0, 0, 0, 0.19]", "table.plane: plane: the normal (a, b, c) is zero"},
      {"palm_normal: [0, 0, 1]", "palm_normal: [0, 0, 0]", "hands.right.palm_normal: expected a non-zero direction"},
      {"      min: [-0.5, -0.2, -0.3]", "      min: [0.5, -0.2, -0.3]", "hands.right.workspace: every min must be below"},
  };
  for (const auto& c : cases) {
    auto robot = ParseRobotYaml(Edited(c.from, c.to), "r.yaml");
    ASSERT_FALSE(robot.ok()) << c.to;
    EXPECT_NE(robot.status().message().find("r.yaml: " + c.expected), std::string::npos) << robot.status().message();
  }
}

TEST(RobotYaml, SyntaxErrorsAndNonMapsDoNotThrow) {
  auto bad = ParseRobotYaml("hands: [1, 2\nname: {", "s.yaml");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("s.yaml: YAML syntax error at line"), std::string::npos)
      << bad.status().message();
  auto scalar = ParseRobotYaml("42", "s.yaml");
  ASSERT_FALSE(scalar.ok());
  auto no_hands = ParseRobotYaml("name: x\n", "s.yaml");
  ASSERT_FALSE(no_hands.ok());
  EXPECT_EQ(no_hands.status().message(), "s.yaml: hands: missing");
  auto missing = ReadRobotFile("/nonexistent/robot.yaml");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kInvalidInput);
}

TEST(RobotYaml, RootFromCameraIsRead) {
  std::string text = IcubText();
  text += "root_from_camera: [[0, 0, 1, 0.1], [-1, 0, 0, 0], [0, -1, 0, 0.3], [0, 0, 0, 1]]\n";
  auto robot = ParseRobotYaml(text, "r.yaml");
  ASSERT_TRUE(robot.ok()) << robot.status().message();
  ASSERT_TRUE(robot->root_from_camera.has_value());
  EXPECT_NEAR((*robot->root_from_camera * Vector3d(0, 0, 1) - Vector3d(1.1, 0, 0.3)).norm(), 0.0, 1e-12);
  auto bad = ParseRobotYaml(IcubText() + "root_from_camera: [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]\n",
                            "r.yaml");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("root_from_camera: the 3x3 block is not a rotation"), std::string::npos);
}

}  // namespace
}  // namespace sq::robot_test
