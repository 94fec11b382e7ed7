// sq-eval end to end: exit codes, files written, scores of a perfect fit, bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

#include <nlohmann/json.hpp>

#include "test_support.h"

namespace sq::sq_eval_tool_test {
namespace {

auto Sh(const std::string& command) { return test::Run(command); }

const std::string kEval = test::ToolPath("sq-eval");
const char* const kPaper[] = {"bottle", "cereal_box", "ball", "mug", "sponge", "toy_car"};

TEST(SqEvalTool, UsageAndExitCodes) {
  EXPECT_EQ(Sh(kEval + " --help").exit_code, 0);
  EXPECT_EQ(Sh(kEval).exit_code, 2);
  const auto unknown = Sh(kEval + " frobnicate");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("unknown subcommand"), std::string::npos);
  for (const char* sub : {"scene", "score", "check", "aggregate", "render"}) {
    const auto help = Sh(kEval + " " + sub + " --help");
    EXPECT_EQ(help.exit_code, 0) << sub;
    EXPECT_NE(help.out.find("--"), std::string::npos) << sub;
    EXPECT_EQ(Sh(kEval + " " + sub + " --no-such-flag").exit_code, 2) << sub;
  }
  EXPECT_EQ(Sh(kEval + " scene --truth t.json").exit_code, 2);  // no shape
  EXPECT_EQ(Sh(kEval + " scene --superquadric 0.1,0.1,0.1,1 --truth t.json").exit_code, 2);  // 4 numbers
}

TEST(SqEvalTool, SceneScoreAggregateRender) {
  const std::string d = test::ScratchDir();
  const auto scene = Sh(kEval + " scene --superquadric 0.03,0.04,0.06,0.2,0.6 --name box --seed 5 -o " + d +
                         "/c.pcd --truth " + d + "/t.json --table " + d + "/table.json");
  ASSERT_EQ(scene.exit_code, 0) << scene.err;
  const auto truth = nlohmann::json::parse(test::ReadText(d + "/t.json"));
  EXPECT_EQ(truth["truth"]["kind"], "superquadric");
  EXPECT_EQ(nlohmann::json::parse(test::ReadText(d + "/table.json"))["plane"][3], 0.19);
  // A "fit" that is the truth itself scores perfectly.
  nlohmann::json fit = {{"superquadric", truth["truth"]["superquadric"]},
                        {"fit", {{"solver", "ceres"}, {"status", "CONVERGENCE"}, {"time_ms", 2.5}}}};
  test::WriteText(d + "/fit.json", fit.dump());
  const auto score = Sh(kEval + " score --truth " + d + "/t.json --fit " + d + "/fit.json --scene s1 -o " + d + "/s.json");
  ASSERT_EQ(score.exit_code, 0) << score.err;
  const auto s = nlohmann::json::parse(test::ReadText(d + "/s.json"));
  EXPECT_EQ(s["solver"], "ceres");
  EXPECT_EQ(s["object"], "box");
  EXPECT_LT(s["fit"]["chamfer_m"].get<double>(), 0.001);
  EXPECT_GT(s["fit"]["iou"].get<double>(), 0.99);
  EXPECT_EQ(s["fit"]["time_ms"], 2.5);
  const auto agg = Sh(kEval + " aggregate --csv " + d + "/r.csv --plots " + d + " -o " + d + "/r.md " + d + "/s.json");
  ASSERT_EQ(agg.exit_code, 0) << agg.err;
  EXPECT_NE(test::ReadText(d + "/r.csv").find("s1,box,ceres,CONVERGENCE"), std::string::npos);
  EXPECT_NE(test::ReadText(d + "/r.md").find("| box | ceres | 1 | 1 |"), std::string::npos);
  EXPECT_TRUE(test::FileExists(d + "/chamfer.png"));
  const auto render = Sh(kEval + " render --cloud " + d + "/c.pcd --fit " + d + "/fit.json --truth " + d +
                          "/t.json -o " + d + "/v.png");
  ASSERT_EQ(render.exit_code, 0) << render.err;
  EXPECT_EQ(test::ReadText(d + "/v.png").substr(1, 3), "PNG");
}

TEST(SqEvalTool, BadInputIsExit3WithoutOutput) {
  const std::string d = test::ScratchDir();
  test::WriteText(d + "/junk.json", "{\"truth\": 3");
  test::WriteText(d + "/notfit.json", "{\"hello\": 1}");
  ASSERT_EQ(Sh(kEval + " scene --superquadric 0.03,0.03,0.03,1,1 -o " + d + "/c.pcd --truth " + d + "/t.json").exit_code, 0);
  auto r = Sh(kEval + " score --truth " + d + "/junk.json --fit " + d + "/notfit.json -o " + d + "/s.json");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("junk.json"), std::string::npos) << r.err;
  r = Sh(kEval + " score --truth " + d + "/t.json --fit " + d + "/notfit.json -o " + d + "/s.json");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("notfit.json: superquadric"), std::string::npos) << r.err;
  EXPECT_FALSE(test::FileExists(d + "/s.json"));
  r = Sh(kEval + " scene --mesh " + d + "/junk.json -o " + d + "/m.pcd --truth " + d + "/mt.json");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_FALSE(test::FileExists(d + "/mt.json"));
  EXPECT_EQ(Sh(kEval + " aggregate " + d + "/notfit.json -o " + d + "/r.md").exit_code, 3);
  EXPECT_FALSE(test::FileExists(d + "/r.md"));
}

}  // namespace
}  // namespace sq::sq_eval_tool_test

namespace sq::sq_eval_tool_test {
namespace {

// Worker processes change nothing but the time: the same bytes as one process, in scene order;
// with --robot every line has both hands scored, and with --table-radius the cloud holds the
// table, sq-filter's chain finds it (the plane it estimates is within a few mm of the truth's).
TEST(SqEvalTool, BatchWorkersGiveTheSameBytes) {
  const std::string d = test::ScratchDir();
  const std::string common = " batch -q --objects paper --count 4 --robot " + test::IcubYamlPath() +
                             " --table-radius 0.15 --chamfer-samples 300 --reference-samples 1000 "
                             "--iou-samples 500";
  const auto one = Sh(kEval + common + " --workers 1 -o " + d + "/one.jsonl");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const auto two = Sh(kEval + common + " --workers 2 -o " + d + "/two.jsonl");
  ASSERT_EQ(two.exit_code, 0) << two.err;
  const std::string a = test::ReadText(d + "/one.jsonl"), b = test::ReadText(d + "/two.jsonl");
  std::istringstream in_a(a), in_b(b);
  int n = 0;
  for (std::string la, lb; std::getline(in_a, la) && std::getline(in_b, lb); ++n) {
    auto ja = nlohmann::json::parse(la), jb = nlohmann::json::parse(lb);
    EXPECT_TRUE(ja["fit"]["time_ms"].is_number()) << la;  // the fit's own record is kept
    EXPECT_EQ(ja["fit"]["solver"], "lm");  // the default, as sq-fit's
    EXPECT_TRUE(ja["fit"]["status"].is_string());
    ja.erase("cpu_ms");  // times differ; everything else is the same bytes
    jb.erase("cpu_ms");
    ja["fit"].erase("time_ms");
    jb["fit"].erase("time_ms");
    for (auto* j : {&ja, &jb})
      for (auto& c : (*j)["grasp"]["candidates"]) c.erase("time_ms");
    EXPECT_EQ(ja.dump(), jb.dump()) << "line " << n;
    EXPECT_EQ(ja["scene"], std::string(kPaper[n]) + "/" + std::to_string(n));
    ASSERT_TRUE(ja["grasp"]["candidates"].is_array());
    EXPECT_EQ(ja["grasp"]["candidates"].size(), 2u) << la;
    ASSERT_EQ(ja["filter"]["status"], "ok") << la;
    const auto plane = ja["filter"]["plane"];
    EXPECT_GT(plane[2].get<double>(), 0.999);                    // normal up
    EXPECT_NEAR(plane[3].get<double>(), 0.19, 0.005) << la;      // the table z = -0.19 m
  }
  EXPECT_EQ(n, 4);
  EXPECT_EQ(Sh(kEval + " batch --workers 0 -o " + d + "/x.jsonl").exit_code, 2);
}

// --solvers: a comma list, one line per scene and solver in the list's order; 'both' is
// ipopt,ceres; an unknown or repeated name is a usage error (exit 2) with no output.
TEST(SqEvalTool, BatchSolversList) {
  const std::string d = test::ScratchDir();
  const std::string common = " batch -q --objects paper --count 1 --chamfer-samples 300 --reference-samples 1000 "
                             "--iou-samples 500";
  auto solvers_of = [&](const std::string& flag) {
    const auto r = Sh(kEval + common + flag + " -o " + d + "/s.jsonl");
    EXPECT_EQ(r.exit_code, 0) << flag << ": " << r.err;
    std::vector<std::string> out;
    std::istringstream in(test::ReadText(d + "/s.jsonl"));
    for (std::string line; std::getline(in, line);) {
      const auto j = nlohmann::json::parse(line);
      EXPECT_EQ(j["solver"], j["fit"]["solver"]) << line;
      out.push_back(j["solver"].get<std::string>());
    }
    return out;
  };
  EXPECT_EQ(solvers_of(""), (std::vector<std::string>{"lm"}));
  EXPECT_EQ(solvers_of(" --solvers ceres,lm"), (std::vector<std::string>{"ceres", "lm"}));
  EXPECT_EQ(solvers_of(" --solvers both"), (std::vector<std::string>{"ipopt", "ceres"}));
  for (const char* bad : {"lm,lm", "newton", "lm,", ""}) {
    const auto r = Sh(kEval + common + " --solvers '" + bad + "' -o " + d + "/bad.jsonl");
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_NE(r.err.find("--solvers"), std::string::npos) << r.err;
    EXPECT_FALSE(test::FileExists(d + "/bad.jsonl")) << bad;
  }
}

// The batch split into shards (as GNU parallel or a Slurm array would run it, one process each)
// gives the same scores as one run, and aggregate reads the JSON lines.
TEST(SqEvalTool, BatchShardsEqualTheWholeRun) {
  const std::string d = test::ScratchDir();
  const std::string common = " batch -q --objects paper --solvers ceres --chamfer-samples 500 --reference-samples 2000 "
                             "--iou-samples 1000";
  ASSERT_EQ(Sh(kEval + common + " --count 3 -o " + d + "/all.jsonl").exit_code, 0);
  ASSERT_EQ(Sh("seq 0 2 | xargs -P 2 -I{} " + kEval + common + " --first {} --count 1 -o " + d + "/part{}.jsonl").exit_code, 0);
  std::vector<nlohmann::json> whole, parts;
  {
    std::istringstream in(test::ReadText(d + "/all.jsonl"));
    for (std::string line; std::getline(in, line);) whole.push_back(nlohmann::json::parse(line));
  }
  for (int k = 0; k < 3; ++k) parts.push_back(nlohmann::json::parse(test::ReadText(d + "/part" + std::to_string(k) + ".jsonl")));
  ASSERT_EQ(whole.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(whole[k]["scene"], parts[k]["scene"]);
    EXPECT_EQ(whole[k]["fit"]["chamfer_m"], parts[k]["fit"]["chamfer_m"]);  // same bytes: deterministic
    EXPECT_EQ(whole[k]["fit"]["iou"], parts[k]["fit"]["iou"]);
  }
  EXPECT_EQ(whole[1]["object"], "cereal_box");
  const auto agg = Sh(kEval + " aggregate -q --csv " + d + "/r.csv -o " + d + "/r.md " + d + "/part0.jsonl " + d +
                      "/part1.jsonl " + d + "/part2.jsonl");
  ASSERT_EQ(agg.exit_code, 0) << agg.err;
  const std::string csv = test::ReadText(d + "/r.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 4);
}

}  // namespace
}  // namespace sq::sq_eval_tool_test

namespace sq::sq_eval_tool_test {
namespace {

// sq-eval check on a scene's cloud: the true shape as the fit is plausible, a model 1.5 times too
// big is not (exit 0 both times: the fit was judged); bad usage and bad input write nothing.
TEST(SqEvalTool, CheckJudgesAFitWithoutTruth) {
  const std::string d = test::ScratchDir();
  ASSERT_EQ(Sh(kEval + " scene --object ball --seed 2 -o " + d + "/c.pcd --truth " + d + "/t.json --table " + d +
               "/table.json").exit_code, 0);
  const auto truth = nlohmann::json::parse(test::ReadText(d + "/t.json"));
  nlohmann::json fit = {{"superquadric", truth["truth"]["superquadric"]}};
  test::WriteText(d + "/fit.json", fit.dump());
  auto r = Sh(kEval + " check --cloud " + d + "/c.pcd --fit " + d + "/fit.json --table " + d + "/table.json -o " + d +
              "/check.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("plausible:"), std::string::npos) << r.err;
  auto check = nlohmann::json::parse(test::ReadText(d + "/check.json"));
  EXPECT_EQ(check["fit"], d + "/fit.json");
  EXPECT_DOUBLE_EQ(check["rule"]["distance_m"].get<double>(), 0.005);
  EXPECT_TRUE(check["check"]["plausible"].get<bool>()) << check.dump();
  EXPECT_GT(check["check"]["near_share"].get<double>(), 0.99);
  EXPECT_NEAR(check["check"]["lowest_point_height_m"].get<double>(), 0.0, 1e-6);
  // The camera sees the ball's upper front from above: up to 1.15 times less than its diameter.
  for (const auto& ratio : check["check"]["best_seen_extent_ratio"]) {
    EXPECT_GT(ratio.get<double>(), 0.98);
    EXPECT_LT(ratio.get<double>(), 1.2);
  }

  for (auto& a : fit["superquadric"]["size"]) a = 1.5 * a.get<double>();
  test::WriteText(d + "/big.json", fit.dump());
  r = Sh(kEval + " check --cloud " + d + "/c.pcd --fit " + d + "/big.json --table " + d + "/table.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("not plausible"), std::string::npos) << r.err;
  check = nlohmann::json::parse(r.out);
  EXPECT_FALSE(check["check"]["plausible"].get<bool>());
  EXPECT_FALSE(check["check"]["near_ok"].get<bool>());
  EXPECT_FALSE(check["check"]["extent_ok"].get<bool>());
  EXPECT_FALSE(check["check"]["support_ok"].get<bool>());

  EXPECT_EQ(Sh(kEval + " check --cloud " + d + "/c.pcd -o " + d + "/x.json").exit_code, 2);  // no --fit
  EXPECT_EQ(Sh(kEval + " check --cloud " + d + "/c.pcd --fit " + d + "/fit.json --min-ratio 2 -o " + d + "/x.json").exit_code,
            2);  // min above max
  test::WriteText(d + "/notfit.json", "{\"hello\": 1}");
  r = Sh(kEval + " check --cloud " + d + "/c.pcd --fit " + d + "/notfit.json -o " + d + "/x.json");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("notfit.json: superquadric"), std::string::npos) << r.err;
  r = Sh(kEval + " check --cloud " + d + "/notfit.json --fit " + d + "/fit.json -o " + d + "/x.json");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_FALSE(test::FileExists(d + "/x.json"));
}

}  // namespace
}  // namespace sq::sq_eval_tool_test
