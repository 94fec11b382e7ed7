// Multi-superquadric models through the tools: sq-fit --parts, sq-grasp on a parts model, sq-eval
// score of a parts model.
#include <algorithm>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "sq/core/superquadric_union.h"
#include "sq/grasp/grasp_parts.h"
#include "sq/grasp/robot.h"
#include "sq/io/cloud_io.h"
#include "sq/io/json_io.h"
#include "test_support.h"

namespace sq::parts_tool_test {
namespace {

Superquadric Box(const Vector3d& size, const Vector3d& center) { return test::AxisAlignedBox(size, center); }

// The surface of the union of the boxes: each one's samples that lie outside the others.
PointCloud UnionCloud(const std::vector<Superquadric>& boxes, std::size_t per_box) {
  PointCloud cloud;
  for (std::size_t k = 0; k < boxes.size(); ++k)
    for (const auto& p : SampleSurfaceUniform(boxes[k], per_box, 20 + k))
      if (!InsideAnyPart(boxes, p, static_cast<int>(k))) cloud.points.push_back(p);
  cloud.width = static_cast<std::uint32_t>(cloud.size());
  cloud.height = 1;
  return cloud;
}

Superquadric FromJson(const nlohmann::json& j) { return *SuperquadricFromJson(j, "test"); }

Vector3d Sorted(Vector3d v) {
  std::sort(v.data(), v.data() + 3);
  return v;
}

// An L: a long bar with a post standing on one end.
std::vector<Superquadric> LShape() {
  return {Box(Vector3d(0.07, 0.025, 0.015), Vector3d(0.0, 0.0, 0.0)),
          Box(Vector3d(0.015, 0.025, 0.05), Vector3d(0.055, 0.0, 0.065))};
}

TEST(SqFitParts, RecoversTheTwoBoxesOfAnL) {
  const std::string dir = test::ScratchDir();
  const auto boxes = LShape();
  const PointCloud cloud = UnionCloud(boxes, 1500);
  ASSERT_TRUE(WriteCloud(cloud, dir + "/l.pcd").ok());
  const auto r = test::Run(test::ToolPath("sq-fit") + " -q --parts " + dir + "/l.pcd -o " + dir + "/fit.json --mesh " +
                           dir + "/fit.ply");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto doc = nlohmann::json::parse(test::ReadText(dir + "/fit.json"));
  // The single-model contract stays: "superquadric" is one fit of the whole cloud.
  ASSERT_TRUE(doc.contains("superquadric"));
  EXPECT_TRUE(SuperquadricFromJson(doc["superquadric"], "superquadric").ok());
  ASSERT_TRUE(doc.contains("parts"));
  ASSERT_EQ(doc["parts"].size(), 2u) << doc["fit"]["parts"].dump();
  EXPECT_EQ(doc["fit"]["parts"]["count"], 2);
  std::size_t points = 0;
  for (const auto& part : doc["parts"]) points += part["points"].get<std::size_t>();
  EXPECT_EQ(points, cloud.size());
  // Each true box is matched by the part nearest its centre: centre within 4 mm, sorted sizes
  // within 3 mm.
  for (const auto& truth : boxes) {
    Superquadric nearest = FromJson(doc["parts"][0]["superquadric"]);
    for (const auto& part : doc["parts"]) {
      const Superquadric s = FromJson(part["superquadric"]);
      if ((s.center - truth.center).norm() < (nearest.center - truth.center).norm()) nearest = s;
    }
    EXPECT_LT((nearest.center - truth.center).norm(), 0.004);
    EXPECT_LT((Sorted(nearest.size) - Sorted(truth.size)).cwiseAbs().maxCoeff(), 0.003);
  }
  // The parts explain the points far better than the single superquadric.
  EXPECT_LT(doc["fit"]["parts"]["mean_distance_m"].get<double>(), 0.002);
  EXPECT_GT(doc["fit"]["parts"]["single_mean_distance_m"].get<double>(),
            2.0 * doc["fit"]["parts"]["mean_distance_m"].get<double>());
  // Both parts in the mesh: twice the triangles of one superquadric mesh.
  const std::string one = EncodePlyMesh(MeshSuperquadric(boxes[0]));
  EXPECT_GT(test::ReadText(dir + "/fit.ply").size(), 2 * one.size() - 1000);
}

TEST(SqFitParts, OneBoxGivesOnePartThatOldReadersTake) {
  const std::string dir = test::ScratchDir();
  const PointCloud cloud = UnionCloud({Box(Vector3d(0.06, 0.03, 0.02), Vector3d(-0.3, 0.1, -0.17))}, 2000);
  ASSERT_TRUE(WriteCloud(cloud, dir + "/box.pcd").ok());
  const std::string fit = test::ToolPath("sq-fit") + " -q " + dir + "/box.pcd";
  const auto single = test::Run(fit + " -o " + dir + "/single.json");
  const auto parts = test::Run(fit + " --parts -o " + dir + "/parts.json");
  ASSERT_EQ(single.exit_code, 0) << single.err;
  ASSERT_EQ(parts.exit_code, 0) << parts.err;
  const auto a = nlohmann::json::parse(test::ReadText(dir + "/single.json"));
  const auto b = nlohmann::json::parse(test::ReadText(dir + "/parts.json"));
  ASSERT_EQ(b["parts"].size(), 1u);
  EXPECT_EQ(a["superquadric"], b["superquadric"]);
  EXPECT_EQ(b["parts"][0]["superquadric"], b["superquadric"]);
  // sq-grasp reads both documents alike.
  const std::string grasp =
      test::ToolPath("sq-grasp") + " -q --robot " + test::IcubYamlPath() + " --hand right --no-ik ";
  const auto ga = test::Run(grasp + dir + "/single.json"), gb = test::Run(grasp + dir + "/parts.json");
  ASSERT_EQ(ga.exit_code, 0) << ga.err;
  ASSERT_EQ(gb.exit_code, 0) << gb.err;
  auto strip = [](nlohmann::json d) {
    d.erase("time_ms");
    for (auto& g : d["grasps"]) {
      g.erase("time_ms");
      g.erase("solve_time_ms");
    }
    return d;
  };
  EXPECT_EQ(strip(nlohmann::json::parse(ga.out)), strip(nlohmann::json::parse(gb.out)));
  EXPECT_FALSE(nlohmann::json::parse(gb.out)["grasps"][0].contains("part"));
}

TEST(SqFitParts, BadInputAndOptions) {
  const std::string dir = test::ScratchDir();
  const std::string tool = test::ToolPath("sq-fit");
  test::WriteText(dir + "/junk.pcd", "# .PCD v0.7\nFIELDS x y\nnonsense\n");
  auto r = test::Run(tool + " --parts " + dir + "/junk.pcd -o " + dir + "/out.json");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("junk.pcd"), std::string::npos) << r.err;
  EXPECT_FALSE(test::FileExists(dir + "/out.json"));
  test::WriteText(dir + "/few.txt", "0 0 0\n1 0 0\n0 1 0\n");
  r = test::Run(tool + " --parts " + dir + "/few.txt -o " + dir + "/out.json");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_FALSE(test::FileExists(dir + "/out.json"));
  EXPECT_EQ(test::Run(tool + " --parts --parts-depth 9 " + dir + "/few.txt").exit_code, 2);
  EXPECT_EQ(test::Run(tool + " --parts --parts-min-points 3 " + dir + "/few.txt").exit_code, 2);
}

// The real drill of superquadric-lib: body, handle and battery pack. One superquadric leaves the
// points about 11 mm from its surface on average; the parts about 3 mm.
TEST(SqFitParts, RealDrillSplitsIntoParts) {
  SQ_REQUIRE_SHARED_DATA();
  const std::string dir = test::ScratchDir();
  const auto r = test::Run(test::ToolPath("sq-fit") + " -q --parts " + test::SharedDataDir() +
                           "/superquadric-lib/example-drill -o " + dir + "/fit.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto doc = nlohmann::json::parse(test::ReadText(dir + "/fit.json"));
  EXPECT_GE(doc["parts"].size(), 2u);
  EXPECT_LE(doc["parts"].size(), 4u);
  const double parts = doc["fit"]["parts"]["mean_distance_m"], single = doc["fit"]["parts"]["single_mean_distance_m"];
  EXPECT_LT(parts, 0.004);
  EXPECT_GT(single, 2.0 * parts);
}

// A YCB scene (the scissors: two blades and two handle loops, flat on the table): the union of the
// parts is far closer to the true mesh than one superquadric (Chamfer below 6 mm and 0.6x the single fit's).
TEST(SqFitParts, YcbScissorsUnionBeatsTheSingleFit) {
  SQ_REQUIRE_SHARED_DATA();
  const std::string dir = test::ScratchDir();
  const std::string eval = test::ToolPath("sq-eval");
  auto r = test::Run(eval + " scene -q --mesh " + test::SharedDataDir() +
                     "/ycb/YcbScissors/textured_simple_reoriented.obj --name scissors --seed 1 --noise 0.002 -o " + dir +
                     "/c.pcd --truth " + dir + "/t.json --table " + dir + "/table.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::Run(test::ToolPath("sq-fit") + " -q --parts --table " + dir + "/table.json " + dir + "/c.pcd -o " + dir +
                "/parts.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json single = nlohmann::json::parse(test::ReadText(dir + "/parts.json"));
  EXPECT_GE(single["parts"].size(), 2u);
  single.erase("parts");
  test::WriteText(dir + "/single.json", single.dump());
  const std::string score = eval + " score -q --truth " + dir + "/t.json --fit ";
  const auto a = test::Run(score + dir + "/single.json"), b = test::Run(score + dir + "/parts.json");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const auto sa = nlohmann::json::parse(a.out), sb = nlohmann::json::parse(b.out);
  EXPECT_EQ(sa["solver"], "lm");
  EXPECT_EQ(sb["solver"], "lm+parts");
  const double c_single = sa["fit"]["chamfer_m"], c_parts = sb["fit"]["chamfer_m"];
  EXPECT_LT(c_parts, 0.006);
  EXPECT_LT(c_parts, 0.6 * c_single);
}

// A standing "hammer": a narrow handle on a head too wide for the hand. Only the handle is
// offered; the head is an obstacle that no sampled point of the hand ellipsoid and no palm enter.
// The handle is shorter than the hand ellipsoid (semi-axis 6 cm), so a hand centred on it alone
// would reach into the head.
std::vector<Superquadric> StandingHammer() {
  return {Box(Vector3d(0.07, 0.07, 0.05), Vector3d(-0.3, 0.1, -0.14)),
          Box(Vector3d(0.015, 0.015, 0.05), Vector3d(-0.3, 0.1, -0.04))};
}

TEST(GraspParts, TakesTheNarrowPartAndKeepsTheHandOutOfEveryPart) {
  auto robot = ReadRobotFile(test::IcubYamlPath());
  ASSERT_TRUE(robot.ok()) << robot.status().message();
  const auto parts = StandingHammer();
  GraspOptions o;
  const PartsGraspResult r = ComputePartsGrasps(parts, robot->table_root, *robot, {"right", "left"}, o);
  ASSERT_TRUE(r.result.status.ok()) << r.result.status.message();
  ASSERT_EQ(r.graspable, std::vector<int>{1});
  ASSERT_EQ(r.result.grasps.size(), 2u);
  for (int part : r.candidate_part) EXPECT_EQ(part, 1);
  ASSERT_GE(r.result.best, 0);
  for (const auto& g : r.result.grasps) {
    if (!g.feasible) continue;
    // The palm outside both parts, every sampled point of H outside the head (within the
    // solver's feasibility tolerance on F^e1).
    for (const auto& s : parts) EXPECT_GT(InsideOutside(s, g.root_from_hand.translation()), 1.0) << g.hand;
    for (const auto& p : g.points_root) EXPECT_GT(std::pow(InsideOutside(parts[0], p), 0.1), 1.0 - 2e-4) << g.hand;
  }
  // Without the head as an obstacle the same hands would put H into it: the constraint matters.
  GraspResult free = ComputeGrasps(parts[1], robot->table_root, *robot, {"right", "left"}, o);
  double least = 1e9;
  for (const auto& g : free.grasps)
    for (const auto& p : g.points_root) least = std::min(least, InsideOutside(parts[0], p));
  EXPECT_LT(least, 1.0);
}

// A part that ComputeGrasps rejects as input (here: far outside every workspace) is not offered and
// the message names it; when every part is rejected, the request is bad input.
TEST(GraspParts, RejectedPartIsSkippedUnlessAllAre) {
  auto robot = ReadRobotFile(test::IcubYamlPath());
  ASSERT_TRUE(robot.ok());
  auto parts = StandingHammer();
  parts.push_back(Box(Vector3d(0.01, 0.01, 0.01), Vector3d(3.0, 0.0, 0.0)));
  GraspOptions o;
  o.reachability.check = false;
  const PartsGraspResult r = ComputePartsGrasps(parts, robot->table_root, *robot, {"right"}, o);
  ASSERT_TRUE(r.result.status.ok()) << r.result.status.message();
  EXPECT_EQ(r.graspable, std::vector<int>{1});
  EXPECT_NE(r.result.message.find("part 2"), std::string::npos) << r.result.message;
  const PartsGraspResult none = ComputePartsGrasps({parts[0], parts[2]}, robot->table_root, *robot, {"right"}, o);
  EXPECT_EQ(none.result.status.code(), StatusCode::kInvalidInput);
  EXPECT_TRUE(none.result.grasps.empty());
}

TEST(GraspParts, ToolWritesThePartOfEveryCandidate) {
  const std::string dir = test::ScratchDir();
  const auto parts = StandingHammer();
  nlohmann::json list = nlohmann::json::array();
  for (const auto& s : parts) list.push_back({{"superquadric", SuperquadricToJson(s)}, {"points", 100}});
  const nlohmann::json model = {{"superquadric", SuperquadricToJson(Box(Vector3d(0.07, 0.07, 0.12), parts[0].center))},
                                {"parts", list},
                                {"fit", {{"solver", "truth"}}}};
  test::WriteText(dir + "/fit.json", model.dump());
  const std::string tool = test::ToolPath("sq-grasp") + " -q --robot " + test::IcubYamlPath() + " --no-ik ";
  auto r = test::Run(tool + dir + "/fit.json -o " + dir + "/g.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto doc = nlohmann::json::parse(test::ReadText(dir + "/g.json"));
  ASSERT_EQ(doc["grasps"].size(), 2u);
  for (const auto& g : doc["grasps"]) EXPECT_EQ(g["part"], 1);
  EXPECT_EQ(doc["part"], 1);
  EXPECT_EQ(doc["parts"].size(), 2u);
  EXPECT_FALSE(doc["parts"][0]["graspable"].get<bool>());
  EXPECT_EQ(FromJson(doc["superquadric"]).size, parts[1].size);
  // A hand aperture narrower than the handle: no part to take, exit 4 with the JSON saying why.
  r = test::Run(tool + "--aperture 0.02 " + dir + "/fit.json -o " + dir + "/g2.json");
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_NE(test::ReadText(dir + "/g2.json").find("aperture"), std::string::npos);
  // A broken part names itself.
  nlohmann::json bad = model;
  bad["parts"][1]["superquadric"]["size"] = {0.01, 0.02};
  test::WriteText(dir + "/bad.json", bad.dump());
  r = test::Run(tool + dir + "/bad.json");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("parts[1]"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace sq::parts_tool_test
