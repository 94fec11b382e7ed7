// The shared option layer of the tools (tools/common/cli.h), tested in-process: the point-or-keyword
// value (sq-fit --viewpoint auto|pcd|none|X,Y,Z).
#include <gtest/gtest.h>

#include <array>
#include <limits>
#include <string>
#include <vector>

#include "cli.h"

namespace sq::cli {
namespace {

const std::vector<std::string> kKeywords = {"auto", "pcd", "none"};

TEST(ParsePointOrKeyword, EachKeywordIsReturnedAsGiven) {
  for (const std::string& k : kKeywords) {
    const auto v = ParsePointOrKeyword("viewpoint", k, kKeywords);
    ASSERT_TRUE(v.ok()) << k << ": " << v.status().message();
    EXPECT_EQ(v->keyword, k);
  }
}

// "X,Y,Z" is three strtod numbers, each the double nearest its decimal text (so exactly the
// compiler's value of the same literal), blanks around them allowed.
TEST(ParsePointOrKeyword, ThreeFiniteNumbersAreAPoint) {
  struct Case {
    std::string text;
    std::array<double, 3> point;
  };
  const double smallest_normal = std::numeric_limits<double>::min();
  for (const Case& c : {Case{"0.1,-0.2,0.35", {0.1, -0.2, 0.35}}, Case{"0,0,0", {0.0, 0.0, 0.0}},
                        Case{"-1e-3,2E2,+3", {-1e-3, 200.0, 3.0}}, Case{"1e300,-7,.5", {1e300, -7.0, 0.5}},
                        Case{"2.2250738585072014e-308,1,1", {smallest_normal, 1.0, 1.0}},
                        // Blanks around a number are allowed on both sides.
                        Case{"1, 2, 3", {1.0, 2.0, 3.0}}, Case{"1 ,2 ,3", {1.0, 2.0, 3.0}},
                        Case{" 0.5\t,-1 , 2 ", {0.5, -1.0, 2.0}}}) {
    const auto v = ParsePointOrKeyword("viewpoint", c.text, kKeywords);
    ASSERT_TRUE(v.ok()) << c.text << ": " << v.status().message();
    EXPECT_TRUE(v->keyword.empty()) << c.text;
    EXPECT_EQ(v->point, c.point) << c.text;
  }
  // Without keywords only a point is accepted.
  const auto v = ParsePointOrKeyword("camera", "1,2,3", {});
  ASSERT_TRUE(v.ok()) << v.status().message();
  EXPECT_EQ(v->point, (std::array<double, 3>{1.0, 2.0, 3.0}));
}

TEST(ParsePointOrKeyword, AnythingElseIsAUsageErrorNamingTheOptionAndTheText) {
  const std::string expected = "--viewpoint: expected X,Y,Z (three finite numbers), auto, pcd or none, got '";
  for (const std::string& text : {
           "1,2",                   // a component missing
           "1,2,3,4", "1,2,3,",     // one too many
           "1,,3", ",2,3",          // an empty component
           "a,b,c", "1,2,x", "1,2,3m", "0.1.2,0,0",  // not numbers
           "1 2,0,0", "1, ,3",      // a blank inside a number, or only blanks
           "0x10,0,0", "0,0X1p3,0",  // hexadecimal
           "inf,0,0", "0,-inf,0", "0,0,nan",  // not finite
           "1e400,0,0",            // overflow
           "1e-400,0,0",           // underflow (to zero)
           "",                     // empty
           "Auto", "auto ", "pcd,none", "near"}) {  // not a keyword (case and spaces count)
    const auto v = ParsePointOrKeyword("viewpoint", text, kKeywords);
    ASSERT_FALSE(v.ok()) << "accepted '" << text << "'";
    EXPECT_EQ(v.status().code(), StatusCode::kInvalidArgument) << text;
    EXPECT_EQ(ExitCodeFor(v.status()), kExitUsage) << text;
    EXPECT_EQ(v.status().message(), expected + text + "'");
  }
  // A keyword of another tool is not one of this one's; the list in the message is this tool's.
  const auto one = ParsePointOrKeyword("camera", "pcd", {"auto"});
  ASSERT_FALSE(one.ok());
  EXPECT_EQ(one.status().message(), "--camera: expected X,Y,Z (three finite numbers) or auto, got 'pcd'");
  const auto none = ParsePointOrKeyword("camera", "auto", {});
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.status().message(), "--camera: expected X,Y,Z (three finite numbers), got 'auto'");
  // A long value is quoted by its first 60 characters only.
  const std::string long_text(100, '7');
  const auto cut = ParsePointOrKeyword("viewpoint", long_text, kKeywords);
  ASSERT_FALSE(cut.ok());
  EXPECT_EQ(cut.status().message(), expected + long_text.substr(0, 60) + "'");
}

}  // namespace
}  // namespace sq::cli
