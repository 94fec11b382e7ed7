// The physics judge (lib/sim): grasp-and-lift trials in MuJoCo of known good and known bad grasps.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>

#include "sq/grasp/grasp.h"
#include "sq/grasp/robot.h"
#include "sq/sim/grasp_trial.h"
#include "test_support.h"

namespace sq::sim_trial_test {
namespace {

constexpr double kTable = -0.19;

std::string RobotPath(const std::string& file) { return std::string(SQ_SOURCE_DIR) + "/robot/" + file; }

// An upright box on the table z = -0.19 at (-0.3, 0), semi-axes `size` along the root axes.
SimScene BoxScene(const Vector3d& size) {
  SimScene s;
  s.table.normal = Vector3d::UnitZ();
  s.table.offset = -kTable;
  const Superquadric box = test::AxisAlignedBox(size, Vector3d(-0.3, 0.0, kTable + size.z()));
  s.object = SimObjectFromSuperquadric(box, "box");
  return s;
}

HandModel Hand(const std::string& robot, const std::string& hand) {
  auto m = ReadHandModel(RobotPath(robot), hand);
  EXPECT_TRUE(m.ok()) << m.status().message();
  return m.ok() ? *m : HandModel{};
}

Isometry3d Pose(const Vector3d& position, const Vector3d& x, const Vector3d& y, const Vector3d& z) {
  Isometry3d t = Isometry3d::Identity();
  t.linear().col(0) = x;
  t.linear().col(1) = y;
  t.linear().col(2) = z;
  t.translation() = position;
  return t;
}

// The right iCub hand beside the box (+y side), palm facing -y, fingers forward (-x), the box's
// 5 cm side between the thumb and the fingers; 1.5 cm between palm and box (sq-grasp's palm
// clearance). `offset` moves the whole grasp (pregrasp too).
struct HandPoses {
  Isometry3d pregrasp, grasp;
};
HandPoses RightHandBesideBox(const Vector3d& box_size, const Vector3d& offset = Vector3d::Zero()) {
  const Isometry3d grasp = Pose(Vector3d(-0.3, box_size.y() + 0.015, kTable + box_size.z()) + offset, -Vector3d::UnitX(),
                                -Vector3d::UnitZ(), -Vector3d::UnitY());
  const RobotDescription robot = test::Icub();
  const Vector3d pre = robot.FindHand("right")->pregrasp_offset_hand;
  return {grasp * Eigen::Translation3d(pre), grasp};
}

const Vector3d kNarrowBox(0.025, 0.035, 0.06);  // 5 x 7 x 12 cm

TEST(SimTrial, NarrowBoxGraspedAcrossItsNarrowSideLifts) {
  const SimScene scene = BoxScene(kNarrowBox);
  const HandPoses p = RightHandBesideBox(kNarrowBox);
  auto r = RunGraspTrial(scene, Hand("icub.yaml", "right"), p.pregrasp, p.grasp);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_TRUE(r->success) << r->ToJson().dump();
  EXPECT_EQ(r->outcome, "lifted");
  EXPECT_NEAR(r->lift_m, 0.10, 0.01);
  EXPECT_LE(r->slip_m, 0.01);
  EXPECT_GE(r->contacts, 2);
  EXPECT_EQ(r->start_penetration_m, 0.0);
  // Mass = volume x 1000 kg/m^3 (the superquadric's exact volume; the mesh is slightly smaller).
  const double volume = test::AxisAlignedBox(kNarrowBox, Vector3d::Zero()).Volume();
  EXPECT_NEAR(r->object_mass_kg, 1000.0 * volume, 0.03 * 1000.0 * volume);
  EXPECT_GT(r->steps, 2000);
}

TEST(SimTrial, TheSameGraspMovedOffDoesNotLift) {
  const SimScene scene = BoxScene(kNarrowBox);
  const HandModel hand = Hand("icub.yaml", "right");
  const HandPoses good = RightHandBesideBox(kNarrowBox);
  const Vector3d approach = (good.grasp.translation() - good.pregrasp.translation()).normalized();
  const Vector3d side = approach.cross(Vector3d::UnitZ()).normalized();
  const std::vector<std::pair<const char*, Vector3d>> offsets = {{"10 cm back along the approach", -0.10 * approach},
                                                                  {"15 cm up", Vector3d(0, 0, 0.15)},
                                                                  {"12 cm sideways", 0.12 * side},
                                                                  {"12 cm to the other side", -0.12 * side}};
  for (const auto& [what, offset] : offsets) {
    const HandPoses p = RightHandBesideBox(kNarrowBox, offset);
    auto r = RunGraspTrial(scene, hand, p.pregrasp, p.grasp);
    ASSERT_TRUE(r.ok()) << what << ": " << r.status().message();
    EXPECT_FALSE(r->success) << what << ": " << r->ToJson().dump();
    EXPECT_LT(r->lift_m, 0.05) << what;
  }
}

TEST(SimTrial, AnObjectWiderThanTheHandDoesNotLift) {
  const Vector3d wide(0.10, 0.035, 0.06);  // 20 cm between where thumb and fingers would go
  auto r = RunGraspTrial(BoxScene(wide), Hand("icub.yaml", "right"), RightHandBesideBox(wide).pregrasp,
                         RightHandBesideBox(wide).grasp);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_FALSE(r->success) << r->ToJson().dump();
}

TEST(SimTrial, SameInputsSameVerdict) {
  const SimScene scene = BoxScene(kNarrowBox);
  const HandModel hand = Hand("icub.yaml", "right");
  const HandPoses p = RightHandBesideBox(kNarrowBox);
  auto a = RunGraspTrial(scene, hand, p.pregrasp, p.grasp);
  auto b = RunGraspTrial(scene, hand, p.pregrasp, p.grasp);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->success, b->success);
  EXPECT_EQ(a->lift_m, b->lift_m);  // bit for bit
  EXPECT_EQ(a->slip_m, b->slip_m);
  EXPECT_EQ(a->contacts, b->contacts);
  EXPECT_EQ(a->max_penetration_m, b->max_penetration_m);
}

TEST(SimTrial, AStartPoseInsideTheObjectOrTheTableFails) {
  const SimScene scene = BoxScene(kNarrowBox);
  const HandModel hand = Hand("icub.yaml", "right");
  // Palm 2 cm into the box (the pregrasp 1.5 cm further off the palm still inside it).
  const HandPoses in_object = RightHandBesideBox(kNarrowBox, Vector3d(0, -0.05, 0));
  auto r = RunGraspTrial(scene, hand, in_object.grasp, in_object.grasp);
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE(r->success);
  EXPECT_EQ(r->outcome, "start_penetrates_object");
  EXPECT_GT(r->start_penetration_m, 0.01);
  EXPECT_EQ(r->steps, 0);
  const HandPoses in_table = RightHandBesideBox(kNarrowBox, Vector3d(0.3, 0, -0.08));
  r = RunGraspTrial(scene, hand, in_table.pregrasp, in_table.grasp);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->outcome, "start_penetrates_table");
}

// The planner's own grasps (sq-grasp's ComputeGrasps on the true box) hold with either iCub hand:
// the simulated hand and the planner agree on the hand frame (x fingers, z out of the right palm,
// out of the back of the left).
TEST(SimTrial, PlannedGraspsOfBothHandsLift) {
  const SimScene scene = BoxScene(kNarrowBox);
  const Superquadric box = test::AxisAlignedBox(kNarrowBox, Vector3d(-0.3, 0.0, kTable + kNarrowBox.z()));
  const GraspResult g = ComputeGrasps(box, scene.table, test::Icub(), {"right", "left"}, GraspOptions{});
  ASSERT_EQ(g.grasps.size(), 2u);
  for (const auto& c : g.grasps) {
    ASSERT_TRUE(c.feasible) << c.hand;
    auto r = RunGraspTrial(scene, Hand("icub.yaml", c.hand), c.root_from_pregrasp, c.root_from_hand);
    ASSERT_TRUE(r.ok()) << r.status().message();
    EXPECT_TRUE(r->success) << c.hand << ": " << r->ToJson().dump();
    // Turned half a turn about the approach, the palm faces away from the box: no lift.
    const Isometry3d flip(Eigen::AngleAxisd(3.14159265358979323846, Vector3d::UnitX()));
    auto wrong = RunGraspTrial(scene, Hand("icub.yaml", c.hand), c.root_from_pregrasp * flip, c.root_from_hand * flip);
    ASSERT_TRUE(wrong.ok());
    EXPECT_FALSE(wrong->success) << c.hand << " turned: " << wrong->ToJson().dump();
  }
}

TEST(SimTrial, ParallelJawFromAboveLifts) {
  const Vector3d size(0.02, 0.03, 0.04);
  const SimScene scene = BoxScene(size);
  // Approach straight down (z), jaws closing along root x across the 4 cm side, palm 2 cm above the top.
  const Isometry3d grasp = Pose(Vector3d(-0.3, 0, kTable + 2 * size.z() + 0.02), Vector3d::UnitX(), -Vector3d::UnitY(),
                                -Vector3d::UnitZ());
  const Isometry3d pregrasp = grasp * Eigen::Translation3d(0, 0, -0.08);
  auto r = RunGraspTrial(scene, Hand("parallel_jaw.yaml", "right"), pregrasp, grasp);
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_TRUE(r->success) << r->ToJson().dump();
  // 12 cm to the side it closes on nothing.
  auto off = RunGraspTrial(scene, Hand("parallel_jaw.yaml", "right"), Eigen::Translation3d(0, 0.12, 0) * pregrasp,
                           Eigen::Translation3d(0, 0.12, 0) * grasp);
  ASSERT_TRUE(off.ok());
  EXPECT_FALSE(off->success);
}

TEST(SimTrial, RobotFilesWithHandModelsStillLoadForTheGraspPlanner) {
  for (const char* file : {"icub.yaml", "parallel_jaw.yaml"}) {
    auto robot = ReadRobotFile(RobotPath(file));
    ASSERT_TRUE(robot.ok()) << file << ": " << robot.status().message();
    EXPECT_NE(robot->FindHand("right"), nullptr) << file;
  }
  // The left iCub hand shares the right's model (a YAML alias), turned to its palm normal -z.
  const HandModel left = Hand("icub.yaml", "left");
  ASSERT_EQ(left.digits.size(), 4u);
  EXPECT_NEAR(left.hand_from_palm.col(2).z(), -1.0, 1e-12);
  EXPECT_NEAR(left.hand_from_palm.determinant(), 1.0, 1e-12);
}

TEST(SimTrial, HandModelErrorsNameTheField) {
  auto none = ParseHandModel("hands: {right: {palm_normal: [0, 0, 1]}}", "r.yaml", "right");
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.status().message().find("r.yaml: hands.right.hand_model: missing"), std::string::npos)
      << none.status().message();
  auto bad = ParseHandModel(
      "hands: {right: {palm_normal: [0, 0, 1], hand_model: {digits: [{name: a, base: [0, 0, 0], direction: [1, 0, 0], "
      "range: [0, 90], effort: -1, phalanges: [0.02]}]}}}",
      "r.yaml", "right");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("hands.right.hand_model.digits[0].effort: expected > 0"), std::string::npos)
      << bad.status().message();
  auto no_hand = ParseHandModel("hands: {right: {palm_normal: [0, 0, 1]}}", "r.yaml", "left");
  EXPECT_FALSE(no_hand.ok());
}

TEST(SimTrial, ObjGroupsAndSlabsAreConvexPieces) {
  const std::string dir = test::ScratchDir();
  // Two unit-ish tetrahedra as two objects.
  test::WriteText(dir + "/parts.obj",
                  "o a\nv 0 0 0\nv 0.01 0 0\nv 0 0.01 0\nv 0 0 0.01\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n"
                  "o b\nv 1 0 0\nv 1.01 0 0\nv 1 0.01 0\nv 1 0 0.01\nf 5 6 7\nf 5 6 8\nf 5 7 8\nf 6 7 8\n");
  auto groups = ReadObjGroups(dir + "/parts.obj");
  ASSERT_TRUE(groups.ok()) << groups.status().message();
  ASSERT_EQ(groups->size(), 2u);
  EXPECT_EQ((*groups)[1].vertices.size(), 4u);
  EXPECT_DOUBLE_EQ((*groups)[1].vertices[0].x(), 1.0);
  // A box mesh cut into 4 slabs along z: each slab spans a quarter of the height.
  const TriangleMesh mesh = MeshSuperquadric(test::AxisAlignedBox(Vector3d(0.02, 0.02, 0.08), Vector3d::Zero()), 10);
  const SimObject slabs = SimObjectFromMeshSlabs(mesh, Vector3d::UnitZ(), 4, "bar");
  ASSERT_EQ(slabs.pieces.size(), 4u);
  double lo = 1, hi = -1;
  for (const auto& v : slabs.pieces[1].vertices) lo = std::min(lo, v.z()), hi = std::max(hi, v.z());
  EXPECT_NEAR(hi - lo, 0.04, 0.002);
}

// A YCB mesh's truth takes the convex pieces of collision_vhacd.obj beside it (same frame, volume
// near the object's: the mustard bottle is 603 g in the YCB set), and slabs when there is none.
TEST(SimTrial, MeshTruthUsesVhacdPiecesElseSlabs) {
  SQ_REQUIRE_SHARED_DATA();
  const std::string ycb = test::SharedDataDir() + "/ycb/YcbMustardBottle";
  const std::string dir = test::ScratchDir();
  auto truth = [&](const std::string& mesh) {
    return nlohmann::json{{"table", {{"plane", {0, 0, 1, 0.19}}}},
                          {"truth",
                           {{"kind", "mesh"},
                            {"name", "mustard"},
                            {"mesh", mesh},
                            {"world_from_object",
                             {{"position", {-0.3, 0, -0.106}}, {"rotation", {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}}}}}}
        .dump();
  };
  test::WriteText(dir + "/t.json", truth(ycb + "/textured_simple_reoriented.obj"));
  auto scene = SimSceneFromTruthFile(dir + "/t.json");
  ASSERT_TRUE(scene.ok()) << scene.status().message();
  EXPECT_EQ(scene->object.decomposition, "vhacd");
  EXPECT_EQ(scene->object.pieces.size(), 4u);
  double lowest = 1.0;
  for (const auto& p : scene->object.pieces)
    for (const auto& v : p.vertices) lowest = std::min(lowest, v.z());
  EXPECT_NEAR(lowest, -0.19, 0.003);  // posed like the mesh: its bottom (z = -0.084) on the table
  // The same mesh alone in a folder: slabs.
  test::WriteText(dir + "/mesh.obj", test::ReadText(ycb + "/textured_simple_reoriented.obj"));
  test::WriteText(dir + "/t2.json", truth("mesh.obj"));
  auto slabs = SimSceneFromTruthFile(dir + "/t2.json", 5);
  ASSERT_TRUE(slabs.ok()) << slabs.status().message();
  EXPECT_EQ(slabs->object.decomposition, "slabs");
  EXPECT_EQ(slabs->object.pieces.size(), 5u);
}

// `sq-eval simulate` (through sq-eval-sim): the output document and the exit codes.
TEST(SimTrial, SimulateSubcommand) {
  const std::string dir = test::ScratchDir();
  const nlohmann::json truth = {
      {"frame", "root"},
      {"table", {{"plane", {0, 0, 1, 0.19}}}},
      {"truth",
       {{"kind", "superquadric"},
        {"name", "box"},
        {"superquadric", {{"size", {0.025, 0.035, 0.06}}, {"epsilon", {0.1, 0.1}}, {"center", {-0.3, 0, -0.13}},
                          {"rotation", {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}}}}}};
  test::WriteText(dir + "/t.json", truth.dump());
  const HandPoses p = RightHandBesideBox(kNarrowBox);
  auto pose = [](const Isometry3d& t) {
    nlohmann::json r = nlohmann::json::array();
    for (int i = 0; i < 3; ++i) r.push_back({t.linear()(i, 0), t.linear()(i, 1), t.linear()(i, 2)});
    return nlohmann::json{{"position", {t.translation().x(), t.translation().y(), t.translation().z()}}, {"rotation", r}};
  };
  nlohmann::json candidate = pose(p.grasp);
  candidate["hand"] = "right";
  candidate["pregrasp"] = pose(p.pregrasp);
  test::WriteText(dir + "/g.json", nlohmann::json({{"best", 0}, {"grasps", {candidate}}}).dump());
  test::WriteText(dir + "/none.json", nlohmann::json({{"best", -1}, {"grasps", {candidate}}}).dump());
  const std::string tool = test::ToolPath("sq-eval") + " simulate --robot " + RobotPath("icub.yaml") + " --truth " + dir +
                           "/t.json ";
  auto ok = test::Run(tool + "--grasp " + dir + "/g.json -o " + dir + "/sim.json");
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  const nlohmann::json out = nlohmann::json::parse(test::ReadText(dir + "/sim.json"));
  EXPECT_EQ(out["grasp"], dir + "/g.json");
  EXPECT_TRUE(out["simulation"]["success"].get<bool>()) << out.dump();
  for (const char* key : {"lift_m", "slip_m", "contacts", "max_penetration_m", "steps", "time_ms"})
    EXPECT_TRUE(out["simulation"].contains(key)) << key;
  // --frames: three pictures drawn by sq-eval-report.
  auto frames = test::Run(tool + "--grasp " + dir + "/g.json --frames " + dir + "/frames -o " + dir + "/sim2.json");
  ASSERT_EQ(frames.exit_code, 0) << frames.err;
  for (const char* f : {"before_closing", "closed", "lifted"})
    EXPECT_TRUE(test::FileExists(dir + "/frames/" + f + ".png")) << f;
  EXPECT_EQ(test::Run(tool + "--grasp " + dir + "/none.json").exit_code, 4);
  EXPECT_EQ(test::Run(tool + "--grasp " + dir + "/g.json --candidate 3").exit_code, 3);
  EXPECT_EQ(test::Run(tool + "--grasp " + dir + "/missing.json").exit_code, 3);
  test::WriteText(dir + "/bare.yaml", "hands: {right: {palm_normal: [0, 0, 1]}}\n");
  auto bare = test::Run(test::ToolPath("sq-eval") + " simulate --robot " + dir + "/bare.yaml --truth " + dir +
                        "/t.json --grasp " + dir + "/g.json");
  EXPECT_EQ(bare.exit_code, 3);
  EXPECT_NE(bare.err.find("hand_model: missing"), std::string::npos) << bare.err;
}

// `sq-eval batch --simulate`: a simulation block in every line; --simulate needs --robot.
TEST(SimTrial, BatchSimulate) {
  const std::string dir = test::ScratchDir();
  const std::string batch = test::ToolPath("sq-eval") + " batch -q --count 2 --objects paper --simulate ";
  auto r = test::Run(batch + "--robot " + RobotPath("icub.yaml") + " -o " + dir + "/b.jsonl");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream in(test::ReadText(dir + "/b.jsonl"));
  int lines = 0;
  for (std::string line; std::getline(in, line); ++lines) {
    const nlohmann::json j = nlohmann::json::parse(line);
    ASSERT_TRUE(j.contains("simulation")) << line;
    EXPECT_TRUE(j["simulation"]["success"].is_boolean());
    EXPECT_NE(j["simulation"]["outcome"], "error") << j["simulation"].dump();
  }
  EXPECT_EQ(lines, 2);
  EXPECT_EQ(test::Run(batch + "-o " + dir + "/c.jsonl").exit_code, 2);
}

}  // namespace
}  // namespace sq::sim_trial_test
