// sq-eval compare (sq/eval/compare.h): the same solid written differently is equal; a 3 mm centre
// move, a 10 % size change, a 4 mm palm move and a 2-degree plane tilt are each caught and named.
#include <gtest/gtest.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include "sq/eval/compare.h"
#include "sq/io/json_io.h"
#include "test_support.h"

namespace sq::eval_compare_test {
namespace {

constexpr double kPi = 3.14159265358979323846;

Superquadric Box() {
  Superquadric s;
  s.size = {0.04, 0.025, 0.06};
  s.epsilon = {0.3, 0.6};
  s.center = {-0.3, 0.02, -0.13};
  s.rotation = Eigen::AngleAxisd(0.7, Vector3d(0.2, 0.3, 1.0).normalized()).toRotationMatrix();
  return s;
}

nlohmann::json FitDoc(const Superquadric& s) {
  return {{"superquadric", SuperquadricToJson(s)}, {"fit", {{"solver", "ceres"}, {"cost", 0.1}, {"time_ms", 3.0}}}};
}

CompareResult Compare(const nlohmann::json& e, const nlohmann::json& a, const CompareOptions& o = {}) {
  auto r = CompareJsonDocuments(e, a, o);
  EXPECT_TRUE(r.ok()) << r.status().message();
  return r.ok() ? *r : CompareResult{};
}

bool Names(const CompareResult& r, const std::string& path) {
  for (const auto& d : r.differences)
    if (d.path == path) return true;
  return false;
}

std::string Listing(const CompareResult& r) {
  std::string s;
  for (const auto& d : r.differences) s += d.path + ": " + d.measured + "\n";
  return s;
}

TEST(Compare, TheSameSolidWrittenDifferentlyIsEqual) {
  const Superquadric s = Box();
  // x and y exchanged (with their semi-axes) and z reversed to keep a right-handed frame.
  Superquadric swapped = s;
  swapped.size = {s.size.y(), s.size.x(), s.size.z()};
  swapped.rotation.col(0) = s.rotation.col(1);
  swapped.rotation.col(1) = s.rotation.col(0);
  swapped.rotation.col(2) = -s.rotation.col(2);
  // Turned 180 degrees about its own x axis.
  Superquadric flipped = s;
  flipped.rotation = s.rotation * Eigen::AngleAxisd(kPi, Vector3d::UnitX()).toRotationMatrix();
  auto diff_time = FitDoc(s);
  diff_time["fit"]["time_ms"] = 99.0;
  diff_time["fit"]["cost"] = 0.2;  // solver diagnostics are not compared
  for (const auto& other : {FitDoc(swapped), FitDoc(flipped), diff_time}) {
    const auto r = Compare(FitDoc(s), other);
    EXPECT_EQ(r.kind, DocumentKind::kFit);
    EXPECT_TRUE(r.equal()) << Listing(r);
  }
  // An ellipsoid is the same solid under any permutation of its axes.
  Superquadric ellipsoid = s, permuted;
  ellipsoid.epsilon = {1.0, 1.0};
  permuted = ellipsoid;
  permuted.size = {s.size.z(), s.size.x(), s.size.y()};
  permuted.rotation << s.rotation.col(2), s.rotation.col(0), s.rotation.col(1);
  EXPECT_TRUE(Compare(FitDoc(ellipsoid), FitDoc(permuted)).equal());
  // The distance of the same solid is zero to rounding, not a sampling floor.
  EXPECT_LT(MeasureSolidDistance({s}, {swapped}, 4000, 1).max_m, 1e-9);
}

TEST(Compare, CatchesACentreMoveAndASizeChangeAndNamesTheField) {
  Superquadric moved = Box();
  moved.center += Vector3d(0.003, 0.0, 0.0);
  auto r = Compare(FitDoc(Box()), FitDoc(moved));
  EXPECT_FALSE(r.equal());
  EXPECT_TRUE(Names(r, "superquadric")) << Listing(r);
  EXPECT_TRUE(Names(r, "superquadric.center")) << Listing(r);
  EXPECT_FALSE(Names(r, "superquadric.size[0]")) << Listing(r);
  // The largest distance of a 3 mm move is 3 mm, where the surface faces the move.
  EXPECT_NEAR(MeasureSolidDistance({Box()}, {moved}, 4000, 1).max_m, 0.003, 0.0003);

  Superquadric taller = Box();
  taller.size.z() *= 1.1;  // 6 mm on a 60 mm semi-axis
  r = Compare(FitDoc(Box()), FitDoc(taller));
  EXPECT_TRUE(Names(r, "superquadric.size[2]")) << Listing(r);
  EXPECT_FALSE(Names(r, "superquadric.center")) << Listing(r);
  // Within a looser tolerance the same change passes.
  CompareOptions loose;
  loose.tolerance_m = 0.007;
  EXPECT_TRUE(Compare(FitDoc(Box()), FitDoc(taller), loose).equal());
}

TEST(Compare, MultiPartModelsCompareAsTheUnionOfTheirParts) {
  Superquadric a = Box(), b = Box();
  b.center += Vector3d(0.0, 0.0, 0.08);
  const nlohmann::json two = {{"superquadric", SuperquadricToJson(a)},
                              {"parts", {{{"superquadric", SuperquadricToJson(a)}}, {{"superquadric", SuperquadricToJson(b)}}}}};
  nlohmann::json reversed = two;
  std::swap(reversed["parts"][0], reversed["parts"][1]);
  EXPECT_TRUE(Compare(two, reversed).equal());
  nlohmann::json one_moved = two;
  b.center.z() += 0.004;
  one_moved["parts"][1]["superquadric"] = SuperquadricToJson(b);
  const auto r = Compare(two, one_moved);
  EXPECT_TRUE(Names(r, "parts")) << Listing(r);
}

nlohmann::json GraspDoc() {
  const Matrix3d rot = Eigen::AngleAxisd(0.5, Vector3d::UnitZ()).toRotationMatrix();
  nlohmann::json g = {{"hand", "right"},
                      {"position", {-0.3, 0.05, -0.1}},
                      {"rotation", ToJsonArray(rot)},
                      {"pregrasp", {{"position", {-0.25, 0.07, -0.1}}, {"rotation", ToJsonArray(rot)}}},
                      {"feasible", true},
                      {"reachability", {{"reachable", true}}},
                      {"time_ms", 2.0}};
  nlohmann::json left = g;
  left["hand"] = "left";
  left["position"] = {-0.3, -0.05, -0.1};
  return {{"best", 0}, {"frame", "root"}, {"grasps", {g, left}}, {"superquadric", SuperquadricToJson(Box())}};
}

TEST(Compare, CatchesAPalmMoveATurnAndAFlagAndNamesTheCandidate) {
  EXPECT_TRUE(Compare(GraspDoc(), GraspDoc()).equal());
  auto moved = GraspDoc();
  moved["grasps"][1]["position"][2] = -0.104;  // 4 mm
  auto r = Compare(GraspDoc(), moved);
  EXPECT_EQ(r.kind, DocumentKind::kGrasp);
  ASSERT_EQ(r.differences.size(), 1u) << Listing(r);
  EXPECT_EQ(r.differences[0].path, "grasps[1].position");

  auto turned = GraspDoc();
  turned["grasps"][0]["rotation"] = ToJsonArray(Matrix3d(Eigen::AngleAxisd(0.5 + 2.0 * kPi / 180.0, Vector3d::UnitZ())));
  EXPECT_TRUE(Names(Compare(GraspDoc(), turned), "grasps[0].rotation"));

  auto other = GraspDoc();
  other["grasps"][0]["reachability"]["reachable"] = false;
  other["best"] = 1;
  r = Compare(GraspDoc(), other);
  EXPECT_TRUE(Names(r, "grasps[0].reachability.reachable")) << Listing(r);
  EXPECT_TRUE(Names(r, "best.hand")) << Listing(r);
}

// The pregrasp's IK: its reachability compared when both documents have it, absent from one (an
// older document) ignored; joint angles and joints_near_limit not compared.
TEST(Compare, PregraspReachabilityComparedWhenBothHaveIt) {
  auto with = GraspDoc();
  for (auto& g : with["grasps"]) {
    g["pregrasp"]["reachability"] = {{"reachable", true}, {"joint_angles_rad", {0.1, 0.2}}};
    g["reachability"]["joints_near_limit"] = nlohmann::json::array();
  }
  EXPECT_TRUE(Compare(GraspDoc(), with).equal()) << Listing(Compare(GraspDoc(), with));
  auto other = with;
  other["grasps"][1]["pregrasp"]["reachability"]["joint_angles_rad"] = {0.3, 0.2};
  other["grasps"][1]["reachability"]["joints_near_limit"] = {{{"name", "elbow"}, {"margin_rad", 0.01}}};
  EXPECT_TRUE(Compare(with, other).equal()) << Listing(Compare(with, other));
  other["grasps"][1]["pregrasp"]["reachability"]["reachable"] = false;
  const auto r = Compare(with, other);
  ASSERT_EQ(r.differences.size(), 1u) << Listing(r);
  EXPECT_EQ(r.differences[0].path, "grasps[1].pregrasp.reachability.reachable");
}

TEST(Compare, CatchesATwoDegreePlaneTiltAndAnOffset) {
  const nlohmann::json table = {{"plane", {0.0, 0.0, 1.0, 0.19}}, {"inliers", 1200}};
  // The same plane written with a non-unit normal is equal.
  EXPECT_TRUE(Compare(table, {{"plane", {0.0, 0.0, 2.0, 0.38}}, {"inliers", 1200}}).equal());
  const double t = 2.0 * kPi / 180.0;
  auto r = Compare(table, {{"plane", {std::sin(t), 0.0, std::cos(t), 0.19}}, {"inliers", 1200}});
  EXPECT_EQ(r.kind, DocumentKind::kPlane);
  ASSERT_EQ(r.differences.size(), 1u) << Listing(r);
  EXPECT_EQ(r.differences[0].path, "plane.normal");
  r = Compare(table, {{"plane", {0.0, 0.0, 1.0, 0.192}}, {"inliers", 1300}});
  EXPECT_TRUE(Names(r, "plane.offset")) << Listing(r);
  EXPECT_TRUE(Names(r, "inliers")) << Listing(r);
}

TEST(Compare, CloudsByCountAndMeanDistance) {
  PointCloud a;
  for (int i = 0; i < 20; ++i)
    for (int j = 0; j < 20; ++j) a.points.emplace_back(0.005 * i, 0.005 * j, 0.5);
  PointCloud b = a;
  EXPECT_TRUE(CompareClouds(a, b, {}).equal());
  for (auto& p : b.points) p.z() += 0.002;
  auto r = CompareClouds(a, b, {});
  ASSERT_EQ(r.differences.size(), 1u);
  EXPECT_EQ(r.differences[0].path, "points");
  b = a;
  b.points.pop_back();
  EXPECT_FALSE(CompareClouds(a, b, {}).equal());
}

TEST(Compare, GenericJsonSkipsTimingsAndTextComparesTokens) {
  const nlohmann::json e = {{"fit", {{"chamfer_m", 0.0021}, {"time_ms", 5.0}}}, {"object", "mug"}};
  nlohmann::json a = e;
  a["fit"]["time_ms"] = 7.0;
  EXPECT_TRUE(Compare(e, a).equal());
  a["fit"]["chamfer_m"] = 0.0022;
  a["extra"] = 1;
  const auto r = Compare(e, a);
  EXPECT_TRUE(Names(r, "fit.chamfer_m")) << Listing(r);
  EXPECT_TRUE(Names(r, "extra")) << Listing(r);

  EXPECT_TRUE(CompareTexts("| mug | 2.46 |\n", "| mug | 2.46 |\n", {}).equal());
  // One unit of the last printed digit is rounding, two are a change.
  EXPECT_TRUE(CompareTexts("a,2.46\n", "a,2.47\n", {}).equal());
  const auto t = CompareTexts("a,2.46\nb,1\n", "a,2.48\nc,1\n", {});
  ASSERT_EQ(t.differences.size(), 2u);
  EXPECT_EQ(t.differences[0].path, "line 1, token 2");
  EXPECT_EQ(t.differences[1].path, "line 2, token 1");
}

TEST(Compare, ToolExitCodesAndReadableDiff) {
  const std::string dir = test::ScratchDir();
  Superquadric moved = Box();
  moved.center.x() += 0.003;
  test::WriteText(dir + "/a.json", FitDoc(Box()).dump());
  test::WriteText(dir + "/b.json", FitDoc(moved).dump());
  test::WriteText(dir + "/bad.json", "{\"superquadric\": {\"size\": [1, 2]}}");
  const std::string tool = test::ToolPath("sq-eval") + " compare ";
  auto run = test::Run(tool + dir + "/a.json " + dir + "/a.json");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  run = test::Run(tool + dir + "/a.json " + dir + "/b.json");
  EXPECT_EQ(run.exit_code, 6) << run.err;
  EXPECT_NE(run.out.find("superquadric.center: expected [-0.3, 0.02, -0.13], actual [-0.297, 0.02, -0.13]; moved 3 mm "
                         "(tolerance 1 mm)"),
            std::string::npos)
      << run.out;
  run = test::Run(tool + "--tolerance-mm 3.5 " + dir + "/a.json " + dir + "/b.json");
  EXPECT_EQ(run.exit_code, 0) << run.out;
  run = test::Run(tool + dir + "/a.json " + dir + "/bad.json");
  EXPECT_EQ(run.exit_code, 3);
  EXPECT_NE(run.err.find("size"), std::string::npos) << run.err;
  run = test::Run(tool + dir + "/a.json " + dir + "/missing.json");
  EXPECT_EQ(run.exit_code, 3);
  EXPECT_NE(run.err.find("missing.json"), std::string::npos) << run.err;
  run = test::Run(tool + dir + "/a.json");
  EXPECT_EQ(run.exit_code, 2);
  run = test::Run(tool + "--tolerance-mm -1 " + dir + "/a.json " + dir + "/b.json");
  EXPECT_EQ(run.exit_code, 2);
}

}  // namespace
}  // namespace sq::eval_compare_test
