// sq-eval batch --parts: a SOLVER+parts line beside every single-fit line, scored as sq-eval score
// scores a parts model, and readable by sq-eval aggregate under the same field names.
#include <gtest/gtest.h>

#include <sstream>

#include <nlohmann/json.hpp>

#include "test_support.h"

namespace sq::eval_batch_parts_test {
namespace {

TEST(EvalBatchParts, ScissorsGetAPartsLineThatBeatsTheSingleFit) {
  SQ_REQUIRE_SHARED_DATA();
  const std::string d = test::ScratchDir();
  const std::string mesh = test::SharedDataDir() + "/ycb/YcbScissors/textured_simple_reoriented.obj";
  const auto r = test::Run(test::ToolPath("sq-eval") + " batch -q --solvers ceres --objects mesh --mesh " + mesh +
                           " --count 2 --table-radius 0.15 --noise 0.002 --parts --robot " + test::IcubYamlPath() +
                           " --chamfer-samples 1000 --reference-samples 5000 --iou-samples 1000 "
                           "--workers 2 -o " + d + "/b.jsonl");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream in(test::ReadText(d + "/b.jsonl"));
  std::vector<nlohmann::json> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(nlohmann::json::parse(l));
  ASSERT_EQ(lines.size(), 4u);  // two scenes x (ceres, ceres+parts)
  for (int s = 0; s < 2; ++s) {
    const auto& single = lines[2 * s];
    const auto& parts = lines[2 * s + 1];
    EXPECT_EQ(single["solver"], "ceres");
    EXPECT_EQ(parts["solver"], "ceres+parts");
    EXPECT_EQ(single["scene"], parts["scene"]);
    // Scissors split (3-4 parts measured) and the union is far closer to the true mesh (3.7-4.2 mm
    // against 8-10 mm for one superquadric, both fitted with the scene's camera).
    EXPECT_GE(parts["fit"]["parts"].get<int>(), 2);
    EXPECT_LT(parts["fit"]["chamfer_m"].get<double>(), 0.7 * single["fit"]["chamfer_m"].get<double>());
    EXPECT_GT(parts["fit"]["time_ms"].get<double>(), single["fit"]["time_ms"].get<double>());
    // Every parts candidate names its part and is judged on that part's true region.
    ASSERT_FALSE(parts["grasp"]["candidates"].empty());
    for (const auto& c : parts["grasp"]["candidates"]) {
      EXPECT_TRUE(c["part"].is_number_integer()) << c.dump();
      EXPECT_GT(c["part_region_samples"].get<int>(), 0);
    }
  }
  // The aggregate keeps the two models apart under its usual columns.
  const auto agg = test::Run(test::ToolPath("sq-eval") + " aggregate -q " + d + "/b.jsonl --csv " + d + "/b.csv -o " + d +
                             "/b.md");
  ASSERT_EQ(agg.exit_code, 0) << agg.err;
  const std::string csv = test::ReadText(d + "/b.csv");
  EXPECT_EQ(csv.rfind("scene,object,solver,fit_status,fit_time_ms,chamfer_mm,iou,", 0), 0u) << csv;
  EXPECT_NE(csv.find(",ceres+parts,"), std::string::npos);
}

}  // namespace
}  // namespace sq::eval_batch_parts_test
