// Fits of the real clouds of ../shared/data (skipped when it is absent) judged without truth:
// every cloud through the built sq-filter and sq-fit with default flags (with the filter's table
// when it finds one), then `sq-eval check` (sq/eval/fit_check.h). The rule for a plausible fit:
// at least 70 % of the points within 5 mm of the surface, model / visible extent 0.85-1.3 on the
// two best-seen axes, and with a table the model's lowest point within 5 mm of it. A cloud that
// meets the rule today asserts it; one that does not asserts its measured level as a floor (a
// comment gives the measured values, what limits the fit, and the goal, the rule). "Best sq-fit
// run": the best of 96 runs over --cost fe1|euclidean|radial, --loss-scale 0.005-0.05,
// --start-epsilon and --seed 1-2 on the same filtered cloud that meets both ratio limits.
#include <algorithm>
#include <cmath>
#include <ostream>

#include <gtest/gtest.h>

#include "sq/io/cloud_io.h"
#include "sq/io/json_io.h"
#include "test_support.h"

namespace sq::real_fit_test {
namespace {

std::string Shared(const std::string& rel) { return test::SharedDataDir() + "/" + rel; }

// What a case must reach: the rule's limits, or floors for a cloud that misses the rule today.
struct Limits {
  double min_share = 0.7;
  double min_ratio = 0.85, max_ratio = 1.3;
  double max_gap_m = 0.005;
  bool plausible = true;  // the verdict must be "plausible" (the limits are the rule's)
};
constexpr Limits kRule{};

void ExpectWithin(const nlohmann::json& check, const Limits& limits, const std::string& what) {
  SCOPED_TRACE(what + ": " + check.dump());
  EXPECT_GE(check["near_share"].get<double>(), limits.min_share);
  for (const auto& r : check["best_seen_extent_ratio"]) {
    ASSERT_TRUE(r.is_number());
    EXPECT_GE(r.get<double>(), limits.min_ratio);
    EXPECT_LE(r.get<double>(), limits.max_ratio);
  }
  if (check["lowest_point_height_m"].is_number())
    EXPECT_LE(std::abs(check["lowest_point_height_m"].get<double>()), limits.max_gap_m);
  if (limits.plausible) EXPECT_TRUE(check["plausible"].get<bool>());
}

// sq-fit [--table TABLE] OBJECT, then sq-eval check on the same cloud: the check block.
nlohmann::json FitAndCheck(const std::string& object, const std::string& table, const std::string& dir) {
  const std::string fit = dir + "/fit.json", out = dir + "/check.json";
  const std::string table_args = table.empty() ? "" : " --table " + table;
  auto r = test::Run(test::ToolPath("sq-fit") + " -q" + table_args + " " + object + " -o " + fit);
  EXPECT_EQ(r.exit_code, 0) << object << ": " << r.err;
  r = test::Run(test::ToolPath("sq-eval") + " check --cloud " + object + " --fit " + fit + table_args + " -o " + out);
  EXPECT_EQ(r.exit_code, 0) << object << ": " << r.err;
  auto doc = ReadJsonFile(out);
  EXPECT_TRUE(doc.ok()) << object;
  return doc.ok() ? (*doc)["check"] : nlohmann::json::object();
}

struct ObjectCloud {
  const char* file;
  Limits limits;
};

// The object-only clouds (no table in view: sq-filter finds none and keeps the object).
// Measured: share within 5 mm, the two best-seen extent ratios (sq-eval check, default flags).
const ObjectCloud kObjectClouds[] = {
    {"superquadric-lib/example-bottle", kRule},  // 80.0 %, 0.91 / 0.86
    // 49.3 %, 0.85 / 0.74: handle, body and battery are not one superquadric (best sq-fit run 52.2 %,
    // --cost radial --seed 2 --start-epsilon 0.5,1; three `sq-fit --parts` parts hold 89.7 % within
    // 5 mm, SurfaceDistance to the nearest part). The estimated camera is 83 degrees off the
    // direction of sq-eval scene's iCub camera (-0.05, 0, 0.33) m; given that camera (--viewpoint)
    // the fit is worse (40.9 %). Goal: the rule.
    {"superquadric-lib/example-drill", {0.47, 0.72, 1.3, 0.005, false}},
    {"pcl/milk.pcd", kRule},                // 88.2 %, 0.97 / 1.11
    {"find-superquadric/box.txt", kRule},   // 93.8 %, 0.91 / 0.95
    {"find-superquadric/car.txt", kRule},   // 81.0 %, 0.92 / 0.86
    // 67.0 %, 0.89 / 0.92: the body fits; the 152 points past its top (the cap, 9 %) are all over
    // 5 mm off, 73.9 % of the others are near. A single model reaches 70 % only by running past the
    // cap (best sq-fit run 72.4 % at ratios 1.29 / 1.30, 351 mm long for 272 mm seen); two
    // `sq-fit --parts` parts hold 88.6 %. Goal: the rule.
    {"find-superquadric/cleanser.txt", {0.66, 0.85, 1.3, 0.005, false}},
    {"find-superquadric/cylinder.txt", kRule},  // 86.7 %, 1.10 / 1.05
    // 44.4 %, 0.84 / 0.63: parts stick out on every side; best sq-fit run 49.2 % (ratios 1.22 /
    // 1.23), three `sq-fit --parts` parts 64.8 %: not one superquadric. Goal: the rule.
    {"find-superquadric/toy.txt", {0.42, 0.60, 1.3, 0.005, false}},
};

void PrintTo(const ObjectCloud& c, std::ostream* os) { *os << c.file; }

class RealObjectFitTest : public ::testing::TestWithParam<ObjectCloud> {};

TEST_P(RealObjectFitTest, DefaultChainFitIsPlausible) {
  SQ_REQUIRE_SHARED_DATA();
  const std::string dir = test::ScratchDir(), object = dir + "/object.pcd";
  auto r = test::Run(test::ToolPath("sq-filter") + " -q " + Shared(GetParam().file) + " -o " + object);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ExpectWithin(FitAndCheck(object, "", dir), GetParam().limits, GetParam().file);
}

INSTANTIATE_TEST_SUITE_P(RealFit, RealObjectFitTest, ::testing::ValuesIn(kObjectClouds),
                         [](const ::testing::TestParamInfo<ObjectCloud>& info) {
                           std::string name = info.param.file;
                           name = name.substr(name.find('/') + 1);
                           std::replace_if(name.begin(), name.end(), [](char c) { return !std::isalnum(c); }, '_');
                           return name;
                         });

// The PCL mug scene with default flags: the filter's table and mug, fitted above the table.
// Measured 81.3 %, extent ratios 0.72 / 0.95, lowest point +0.0 mm: the handle widens the visible
// extent past the body the superquadric models (116 points past the body's side, 112 of them over
// 5 mm off); a single model meets the ratio only as a pinched shape spanning body and handle
// (best sq-fit run 76.5 %, ratios 1.16 / 1.11, e1 1.74). Goal: the rule.
TEST(RealFitSceneTest, MugSceneMug) {
  SQ_REQUIRE_SHARED_DATA();
  const std::string dir = test::ScratchDir(), table = dir + "/table.json", mug = dir + "/mug.pcd";
  auto r = test::Run(test::ToolPath("sq-filter") + " -q " + Shared("pcl/table_scene_mug_stereo_textured.pcd") +
                     " --table " + table + " -o " + mug);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ExpectWithin(FitAndCheck(mug, table, dir), {0.7, 0.70, 1.3, 0.005, false}, "mug");
}

// The PCL milk scene (sq-filter --all): the cluster of each object found by its pixel box in the
// 640 x 480 Kinect image (f = 525), as in filter_real_data_test.cpp, fitted above the table.
struct MilkObject {
  const char* name;
  int u0, v0, u1, v1;
  Limits limits;
};
const MilkObject kMilkObjects[] = {
    {"carton", 235, 75, 325, 220, kRule},  // 86.8 %, 0.92 / 1.06, -0.0 mm
    {"bleach", 405, 90, 495, 250, kRule},  // 90.0 %, 0.92 / 0.94, +0.0 mm
    // 74.0 %, 0.93 / 0.84, +0.0 mm: the fe1 fit with the 2 % Cauchy scale leaves the silhouette
    // points out and is 97 mm wide for 115 mm seen; --cost radial --loss-scale 0.05 --seed 2 is
    // plausible (82.6 %, 1.00 / 0.97). Not as defaults (fit_generators_bench tuning generators,
    // p90 Chamfer): those two flags take random noise2 from 2.94 to 5.41 mm and tower bbox10 from
    // 6.95 to 17.21, --loss-scale 0.035 alone endon bbox10 from 2.99 to 12.39. Goal: the rule.
    {"detergent", 90, 150, 190, 290, {0.7, 0.82, 1.3, 0.005, false}},
};

TEST(RealFitSceneTest, MilkSceneThreeObjects) {
  SQ_REQUIRE_SHARED_DATA();
  const std::string dir = test::ScratchDir(), table = dir + "/table.json";
  auto r = test::Run(test::ToolPath("sq-filter") + " -q " + Shared("pcl/milk_cartoon_all_small_clorox.pcd") +
                     " --all --table " + table + " -o " + dir + "/cluster.pcd");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const auto& object : kMilkObjects) {
    std::string owner;
    std::size_t best = 0;
    for (int k = 0;; ++k) {
      const std::string path = dir + "/cluster_" + std::to_string(k) + ".pcd";
      if (!test::FileExists(path)) break;
      auto c = ReadCloud(path);
      ASSERT_TRUE(c.ok());
      std::size_t inside = 0;
      for (const auto& p : c->cloud.points) {
        const double u = 525.0 * p.x() / p.z() + 319.5, v = 525.0 * p.y() / p.z() + 239.5;
        inside += u >= object.u0 && u <= object.u1 && v >= object.v0 && v <= object.v1;
      }
      if (inside > best) best = inside, owner = path;
    }
    ASSERT_FALSE(owner.empty()) << object.name;
    ExpectWithin(FitAndCheck(owner, table, dir), object.limits, object.name);
  }
}

}  // namespace
}  // namespace sq::real_fit_test
