// Golden-output regression: scripts/golden.sh run into a scratch directory must reproduce the
// committed files in tests/golden/expected within tolerances. A change in results fails here; if
// the change is intended, regenerate with `make -C scripts golden` and review the diff.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include <nlohmann/json.hpp>

#include "test_support.h"

namespace sq::eval_golden_test {
namespace {

namespace fs = std::filesystem;

bool Close(double a, double b) { return std::abs(a - b) <= 1e-9 + 1e-6 * std::abs(b); }

void CompareJson(const nlohmann::json& got, const nlohmann::json& want, const std::string& where) {
  if (want.is_number() && got.is_number()) {
    EXPECT_TRUE(Close(got.get<double>(), want.get<double>())) << where << ": " << got << " vs " << want;
  } else if (want.is_object() && got.is_object()) {
    for (const auto& [key, value] : want.items()) {
      if (!got.contains(key)) {
        ADD_FAILURE() << where << "." << key << ": missing";
        continue;
      }
      CompareJson(got[key], value, where + "." + key);
    }
    for (const auto& [key, value] : got.items())
      EXPECT_TRUE(want.contains(key)) << where << "." << key << ": new field";
  } else if (want.is_array() && got.is_array()) {
    ASSERT_EQ(got.size(), want.size()) << where;
    for (std::size_t i = 0; i < want.size(); ++i) CompareJson(got[i], want[i], where + "[" + std::to_string(i) + "]");
  } else {
    EXPECT_EQ(got, want) << where;
  }
}

// Text files (clouds, CSV, Markdown): token by token, numbers within a tolerance that allows the
// last printed digit to move.
void CompareText(const std::string& got, const std::string& want, const std::string& where) {
  auto tokens = [](std::string s) {
    for (char& c : s)
      if (c == ',' || c == '|' || c == '/' || c == '(' || c == ')') c = ' ';
    std::istringstream in(s);
    std::vector<std::string> t;
    for (std::string w; in >> w;) t.push_back(w);
    return t;
  };
  const auto g = tokens(got), w = tokens(want);
  ASSERT_EQ(g.size(), w.size()) << where << ": token count differs";
  for (std::size_t i = 0; i < w.size(); ++i) {
    char* end_g = nullptr;
    char* end_w = nullptr;
    const double a = std::strtod(g[i].c_str(), &end_g), b = std::strtod(w[i].c_str(), &end_w);
    if (*end_w == '\0' && end_w != w[i].c_str()) {
      ASSERT_TRUE(*end_g == '\0') << where << " token " << i << ": " << g[i] << " vs " << w[i];
      const std::size_t dot = w[i].find('.');
      const double ulp = dot == std::string::npos ? 1.0 : std::pow(10.0, -static_cast<double>(w[i].size() - dot - 1));
      EXPECT_LE(std::abs(a - b), std::max(2.0 * ulp, 1e-6 * std::abs(b))) << where << " token " << i;
    } else {
      EXPECT_EQ(g[i], w[i]) << where << " token " << i;
    }
  }
}

TEST(EvalGolden, ScenesScoresAndAggregatesMatchTheCommittedOutputs) {
  const std::string expected = std::string(SQ_SOURCE_DIR) + "/tests/golden/expected";
  const std::string out = test::ScratchDir() + "/golden";
  const auto run = test::Run(std::string(SQ_SOURCE_DIR) + "/scripts/golden.sh '" + fs::path(SQ_TOOLS_DIR).parent_path().string() +
                             "' '" + out + "'");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  int compared = 0;
  for (const auto& entry : fs::directory_iterator(expected)) {
    const std::string name = entry.path().filename().string();
    const std::string got_path = out + "/" + name;
    ASSERT_TRUE(test::FileExists(got_path)) << name << " was not produced";
    const std::string want = test::ReadText(entry.path().string()), got = test::ReadText(got_path);
    if (entry.path().extension() == ".json")
      CompareJson(nlohmann::json::parse(got), nlohmann::json::parse(want), name);
    else
      CompareText(got, want, name);
    ++compared;
  }
  EXPECT_GE(compared, 8);
  // Nothing produced that the expected set does not hold (a new output needs a regeneration).
  for (const auto& entry : fs::directory_iterator(out))
    EXPECT_TRUE(fs::exists(expected + "/" + entry.path().filename().string())) << entry.path() << " is not in the golden set";
}

}  // namespace
}  // namespace sq::eval_golden_test
