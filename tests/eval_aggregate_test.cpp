// Aggregation of score files, the report, plots and pictures.
#include <gtest/gtest.h>

#include "sq/eval/aggregate.h"
#include "sq/render/plot.h"
#include "sq/render/render.h"

namespace sq::eval_aggregate_test {
namespace {

nlohmann::json ScoreDoc(const std::string& object, const std::string& solver, double chamfer_m, double time_ms,
                        bool passed, const std::string& failed_check = "") {
  nlohmann::json checks = {{"centred", {{"passed", true}}}, {"palm_outside", {{"passed", true}}}};
  if (!failed_check.empty()) checks[failed_check] = {{"passed", false}};
  return {{"scene", object + "/0"},
          {"object", object},
          {"solver", solver},
          {"fit", {{"status", "Solve_Succeeded"}, {"time_ms", time_ms}, {"chamfer_m", chamfer_m}, {"iou", 0.9},
                   {"size_error_max_m", 0.001}, {"center_error_m", 0.002}}},
          {"grasp", {{"best", 0}, {"passed", passed},
                     {"candidates", {{{"hand", "right"}, {"time_ms", 4.0}, {"passed", passed}, {"offset_m", 0.005},
                                      {"table_clearance_m", 0.01}, {"width_m", 0.05}, {"checks", checks}},
                                     {{"hand", "left"}, {"time_ms", 6.0}, {"passed", false}}}}}}};
}

TEST(Aggregate, QuantilesInterpolate) {
  EXPECT_DOUBLE_EQ(Quantile({3, 1, 2}, 0.5), 2.0);
  EXPECT_DOUBLE_EQ(Quantile({1, 2, 3, 4}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Quantile({1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11}, 0.9), 10.0);
  EXPECT_TRUE(std::isnan(Quantile({}, 0.5)));
}

TEST(Aggregate, SimulationBlockBesideTheChecks) {
  std::vector<EvalRow> rows;
  nlohmann::json a = ScoreDoc("ball", "ceres", 0.001, 5, true), b = ScoreDoc("ball", "ceres", 0.001, 5, true),
                 c = ScoreDoc("box", "ceres", 0.001, 5, false, "width"), d = ScoreDoc("box", "ceres", 0.001, 5, true);
  a["simulation"] = {{"success", true}, {"outcome", "lifted"}, {"lift_m", 0.1}, {"slip_m", 0.001}};
  b["simulation"] = {{"success", false}, {"outcome", "slipped"}, {"lift_m", 0.095}, {"slip_m", 0.0123}};
  c["simulation"] = {{"success", true}, {"outcome", "lifted"}, {"lift_m", 0.101}, {"slip_m", 0.002}};
  c["scene"] = "box/1";
  for (const auto& doc : {a, b, c, d}) rows.push_back(*EvalRowFromJson(doc, "s.json"));
  EXPECT_TRUE(rows[1].has_simulation);
  EXPECT_EQ(rows[1].sim_outcome, "slipped");
  EXPECT_FALSE(rows[3].has_simulation);
  const std::string md = SimulationReport(rows);
  EXPECT_NE(md.find("| ball | ceres | 2 | 1 (50 %) | 2 (100 %) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| box | ceres | 1 | 1 (100 %) | 0 (0 %) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| all | ceres | 3 | 2 (67 %) | 2 (67 %) |"), std::string::npos) << md;
  EXPECT_NE(md.find("| ball/0 | ceres | no | yes | slipped | 95.0 | 12.3 | - |"), std::string::npos) << md;
  EXPECT_NE(md.find("| box/1 | ceres | yes | no | lifted | 101.0 | 2.0 | width |"), std::string::npos) << md;
  EXPECT_EQ(md.find("| ball/0 | ceres | yes"), std::string::npos) << md;  // agreeing rows are not listed
  EXPECT_EQ(SimulationReport({rows[3]}), "");
}

TEST(Aggregate, RowsSummariesCsvAndReport) {
  std::vector<EvalRow> rows;
  const nlohmann::json docs[] = {ScoreDoc("ball", "ipopt", 0.001, 5, true), ScoreDoc("ball", "ipopt", 0.003, 7, false, "centred"),
                                 ScoreDoc("ball", "ceres", 0.002, 3, true), ScoreDoc("box", "ipopt", 0.004, 9, true)};
  for (const auto& d : docs) {
    auto r = EvalRowFromJson(d, "s.json");
    ASSERT_TRUE(r.ok()) << r.status().message();
    rows.push_back(*r);
  }
  EXPECT_DOUBLE_EQ(rows[0].grasp_time_all_ms, 10.0);
  EXPECT_EQ(rows[1].reasons, std::vector<std::string>{"centred"});
  const auto groups = Summarise(rows);
  ASSERT_EQ(groups.size(), 5u);  // ball/ceres, ball/ipopt, box/ipopt, all/ceres, all/ipopt
  const GroupSummary& ball_ipopt = groups[1];
  EXPECT_EQ(ball_ipopt.object, "ball");
  EXPECT_EQ(ball_ipopt.solver, "ipopt");
  EXPECT_EQ(ball_ipopt.scenes, 2);
  EXPECT_EQ(ball_ipopt.grasps_passed, 1);
  EXPECT_DOUBLE_EQ(ball_ipopt.chamfer_median_m, 0.002);
  EXPECT_DOUBLE_EQ(ball_ipopt.fit_time_median_ms, 6.0);
  EXPECT_EQ(ball_ipopt.failed_checks.at("centred"), 1);
  EXPECT_EQ(groups[4].object, "all");
  EXPECT_EQ(groups[4].scenes, 3);
  const std::string csv = EncodeCsv(rows);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);
  EXPECT_NE(csv.find("ball/0,ball,ipopt,Solve_Succeeded,5.000,1.000,0.9000"), std::string::npos) << csv;
  const std::string md = MarkdownReport(groups, {});
  EXPECT_NE(md.find("| ball | ipopt | 2 | 1 | 50 % |"), std::string::npos) << md;
  EXPECT_NE(md.find("not a robot"), std::string::npos);
  EXPECT_NE(md.find("1.8-2.75"), std::string::npos);
  EXPECT_FALSE(EvalRowFromJson(nlohmann::json::object(), "x.json").ok());
}

bool IsPng(const std::string& bytes) { return bytes.size() > 100 && bytes.compare(1, 3, "PNG") == 0; }

TEST(Plot, BoxPlotsArePngsAndEmptyInputIsAnError) {
  auto png = BoxPlotPng({{"a", {1, 2, 3, 4}}, {"b", {2, 5, NAN}}}, {"title", "x [mm]", false});
  ASSERT_TRUE(png.ok());
  EXPECT_TRUE(IsPng(*png));
  EXPECT_TRUE(BoxPlotPng({{"a", {0.1, 10, 1000}}}, {"log", "t [ms]", true}).ok());
  EXPECT_FALSE(BoxPlotPng({{"a", {NAN}}}, {"t", "x", false}).ok());
  EXPECT_FALSE(BoxPlotPng({{"a", {-1.0}}}, {"t", "x", true}).ok());
}

TEST(Render, DrawsWhatItIsGiven) {
  RenderInput in;
  Superquadric fit;
  fit.size = Vector3d(0.03, 0.03, 0.06);
  fit.center = Vector3d(-0.3, 0, -0.13);
  for (const auto& p : SampleSurfaceUniform(fit, 500, 1)) in.cloud.points.push_back(p);
  auto plain = RenderPng(in, {});
  ASSERT_TRUE(plain.ok()) << plain.status().message();
  EXPECT_TRUE(IsPng(*plain));
  in.fit = fit;
  HandPose hand;
  hand.position = Vector3d(-0.3, 0.06, -0.13);
  hand.ellipsoid.size = Vector3d(0.03, 0.06, 0.03);
  hand.ellipsoid.center = Vector3d(-0.3, 0.03, -0.13);
  in.hands.push_back(hand);
  in.table = Plane{Vector3d::UnitZ(), 0.19};
  auto full = RenderPng(in, {});
  ASSERT_TRUE(full.ok());
  EXPECT_NE(*full, *plain);
  EXPECT_EQ(*full, *RenderPng(in, {}));  // deterministic
  RenderOptions bad;
  bad.width_px = 10;
  EXPECT_FALSE(RenderPng(in, bad).ok());
  EXPECT_FALSE(RenderPng(RenderInput{}, {}).ok());
}

}  // namespace
}  // namespace sq::eval_aggregate_test
