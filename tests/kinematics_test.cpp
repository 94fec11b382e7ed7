#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sq/grasp/kinematics.h"
#include "sq/grasp/robot.h"
#include "test_support.h"

namespace sq::kinematics_test {
namespace {

using test::Icub;

Eigen::VectorXd RandomPosture(const DhChain& chain, std::mt19937_64& rng) {
  Eigen::VectorXd q(chain.NumJoints());
  for (int i = 0; i < chain.NumJoints(); ++i)
    q[i] = std::uniform_real_distribution<double>(chain.links[i].min_rad, chain.links[i].max_rad)(rng);
  return q;
}

// The iCub arm hangs straight down at the zero posture (method.md section 5 table): shoulder
// 0.1101 m to the side at 0.1753 m above the waist, upper arm sqrt(0.015^2 + 0.15228^2), forearm
// 0.1413 m, then the hand's 0.0625 m along x, the fingers pointing down and the right palm facing
// the body (hand z = -y_root).
TEST(Kinematics, IcubZeroPostureHangsDown) {
  const RobotDescription robot = Icub();
  const DhChain& arm = robot.FindHand("right")->arm;
  const std::vector<Vector3d> joints = arm.JointPositions(Eigen::VectorXd::Zero(10));
  ASSERT_EQ(joints.size(), 12u);
  const Vector3d shoulder = joints[4], elbow = joints[6], wrist = joints[8];
  EXPECT_NEAR(shoulder.y(), 0.110116, 1e-5);
  EXPECT_NEAR(shoulder.z(), 0.1753, 1e-5);
  EXPECT_NEAR((elbow - shoulder).norm(), std::hypot(0.015, 0.15228), 1e-9);
  EXPECT_NEAR((wrist - elbow).norm(), std::hypot(0.015, 0.1413), 1e-9);
  const Isometry3d hand = arm.Forward(Eigen::VectorXd::Zero(10));
  EXPECT_NEAR(hand.linear().col(0).z(), -1.0, 1e-9);  // fingers down
  EXPECT_NEAR(hand.linear().col(2).y(), -1.0, 1e-9);  // right palm normal towards the body
  EXPECT_NEAR(hand.translation().z(), 0.1753 - 0.15228 - 0.1413 - 0.0625, 1e-9);
}

// The left table (method.md: "left arm differences") must give the mirror image of the right arm
// in the root's x-z plane for the same joint angles (torso at zero).
TEST(Kinematics, LeftArmMirrorsRightArm) {
  const RobotDescription robot = Icub();
  const DhChain& right = robot.FindHand("right")->arm;
  const DhChain& left = robot.FindHand("left")->arm;
  std::mt19937_64 rng(3);
  const Eigen::Matrix3d mirror = Eigen::Vector3d(1, -1, 1).asDiagonal();
  for (int k = 0; k < 20; ++k) {
    Eigen::VectorXd q = RandomPosture(right, rng);
    q.head<3>().setZero();
    const Isometry3d r = right.Forward(q), l = left.Forward(q);
    EXPECT_NEAR((l.translation() - mirror * r.translation()).norm(), 0.0, 1e-9);
    EXPECT_NEAR((l.linear().col(0) - mirror * r.linear().col(0)).norm(), 0.0, 1e-9);  // fingers
    // Palm normals mirror too: the right's is +z, the left's -z.
    EXPECT_NEAR((-l.linear().col(2) - mirror * r.linear().col(2)).norm(), 0.0, 1e-9);
  }
}

TEST(Kinematics, JacobianMatchesFiniteDifferences) {
  const DhChain arm = Icub().FindHand("right")->arm;  // a copy: Icub() is a temporary
  std::mt19937_64 rng(5);
  for (int k = 0; k < 5; ++k) {
    const Eigen::VectorXd q = RandomPosture(arm, rng);
    const auto j = arm.Jacobian(q);
    const Isometry3d t0 = arm.Forward(q);
    for (int i = 0; i < 10; ++i) {
      Eigen::VectorXd qp = q, qm = q;
      const double h = 1e-6;
      qp[i] += h;
      qm[i] -= h;
      const Isometry3d tp = arm.Forward(qp), tm = arm.Forward(qm);
      const Vector3d dp = (tp.translation() - tm.translation()) / (2 * h);
      const Vector3d dw = RotationVectorFromRotation(tp.linear() * tm.linear().transpose()) / (2 * h);
      EXPECT_NEAR((j.block<3, 1>(0, i) - dp).norm(), 0.0, 1e-6) << "joint " << i;
      EXPECT_NEAR((j.block<3, 1>(3, i) - dw).norm(), 0.0, 1e-6) << "joint " << i;
    }
    (void)t0;
  }
}

TEST(Kinematics, IkRecoversReachablePosesWithinLimits) {
  const DhChain arm = Icub().FindHand("right")->arm;  // a copy: Icub() is a temporary
  std::mt19937_64 rng(11);
  int solved = 0;
  const int n = 30;
  for (int k = 0; k < n; ++k) {
    const Isometry3d target = arm.Forward(RandomPosture(arm, rng));
    const IkResult r = SolveIk(arm, target, IkOptions{});
    for (int i = 0; i < 10; ++i) {
      EXPECT_GE(r.joints_rad[i], arm.links[i].min_rad - 1e-12);
      EXPECT_LE(r.joints_rad[i], arm.links[i].max_rad + 1e-12);
    }
    // The reported errors are the true ones at the returned angles.
    const Isometry3d reached = arm.Forward(r.joints_rad);
    EXPECT_NEAR((reached.translation() - target.translation()).norm(), r.position_error_m, 1e-12);
    if (r.position_error_m < 1e-3 && r.orientation_error_rad < 1e-2) ++solved;
  }
  EXPECT_GE(solved, n - 2);  // local minima at the joint limits may defeat a start or two
}

TEST(Kinematics, IkReportsUnreachableTargets) {
  const DhChain arm = Icub().FindHand("right")->arm;  // a copy: Icub() is a temporary
  Isometry3d target = Isometry3d::Identity();
  target.translation() = Vector3d(-1.5, 0.1, 0.0);  // 1.5 m in front: beyond the arm's 0.36 m
  const IkResult r = SolveIk(arm, target, IkOptions{});
  EXPECT_FALSE(r.reachable);
  EXPECT_GT(r.position_error_m, 0.9);
}

// Targets whose IK without the margin ends with a joint at its limit (the arm has four joints
// more than the pose needs): with the default margin every such joint leaves its limit by most of
// the margin, the pose reached as closely.
TEST(Kinematics, JointLimitMarginKeepsJointsOffTheirLimits) {
  const DhChain arm = Icub().FindHand("right")->arm;  // a copy: Icub() is a temporary
  IkOptions off;
  off.joint_limit_margin_rad = 0.0;
  const IkOptions on;  // the default margin, 5 deg
  ASSERT_NEAR(on.joint_limit_margin_rad, 5.0 * M_PI / 180.0, 1e-12);
  std::mt19937_64 rng(7);
  int pinned = 0, freed = 0;
  for (int k = 0; k < 40; ++k) {
    Eigen::VectorXd q = RandomPosture(arm, rng);
    const int j = k % 10;  // one joint of the true posture at a limit
    q[j] = k % 2 == 0 ? arm.links[j].min_rad : arm.links[j].max_rad;
    const Isometry3d target = arm.Forward(q);
    const IkResult a = SolveIk(arm, target, off);
    if (!(a.position_error_m < off.position_tolerance_m)) continue;
    const auto at_limit = JointsNearLimits(arm, a.joints_rad, 1e-9);
    if (at_limit.empty()) continue;
    ++pinned;
    const IkResult b = SolveIk(arm, target, on);
    EXPECT_TRUE(b.reachable) << k;
    EXPECT_LT(b.position_error_m, on.position_tolerance_m) << k;
    EXPECT_LT(b.orientation_error_rad, on.orientation_tolerance_rad) << k;
    bool all_free = true;
    for (const JointNearLimit& p : at_limit) {
      const DhLink& l = arm.links[p.index];
      const double d = std::min(b.joints_rad[p.index] - l.min_rad, l.max_rad - b.joints_rad[p.index]);
      if (d < 0.8 * on.joint_limit_margin_rad) all_free = false;
    }
    freed += all_free ? 1 : 0;
  }
  EXPECT_GE(pinned, 10);
  EXPECT_GE(freed, pinned * 8 / 10) << freed << " of " << pinned;
}

TEST(Kinematics, JointsNearLimitsNamesTheJoint) {
  const DhChain arm = Icub().FindHand("right")->arm;
  Eigen::VectorXd q = arm.MidRange();
  q[6] = arm.links[6].max_rad - 0.01;  // the elbow, 0.01 rad below its maximum
  const auto near = JointsNearLimits(arm, q, 0.05);
  ASSERT_EQ(near.size(), 1u);
  EXPECT_EQ(near[0].name, "elbow");
  EXPECT_EQ(near[0].index, 6);
  EXPECT_DOUBLE_EQ(near[0].limit_rad, arm.links[6].max_rad);
  EXPECT_NEAR(near[0].margin_rad, 0.01, 1e-12);
  EXPECT_TRUE(JointsNearLimits(arm, q, 0.005).empty());
  EXPECT_DOUBLE_EQ(JointLimitCost(arm, arm.MidRange(), 0.1), 0.0);
  EXPECT_NEAR(JointLimitCost(arm, q, 0.04), std::pow(0.03 / 0.04, 2), 1e-12);
}

TEST(Kinematics, ValidateChainNamesTheLink) {
  DhChain chain;
  EXPECT_FALSE(ValidateDhChain(chain).ok());
  chain.links.push_back({"elbow", 0, 0, 0, 0, 1.0, 0.5});
  const Status st = ValidateDhChain(chain);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("links[0] (elbow)"), std::string::npos);
}

}  // namespace
}  // namespace sq::kinematics_test
