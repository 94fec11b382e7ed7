#include "sq/core/superquadric_union.h"

#include <cmath>

#include <gtest/gtest.h>

#include "sq/eval/score.h"
#include "sq/eval/true_shape.h"
#include "sq/io/json_io.h"
#include "test_support.h"

namespace sq::parts_model_test {
namespace {

// Rounded boxes (exponents 0.2).
Superquadric Box(const Vector3d& size, const Vector3d& center) { return test::AxisAlignedBox(size, center, 0.2); }

TEST(PartsModel, UnionSamplesAreUniformAndOnTheOuterSurface) {
  // Two equal boxes apart, and a third box straddling the first: samples go by exposed area.
  const Superquadric a = Box(Vector3d(0.05, 0.02, 0.02), Vector3d(0, 0, 0));
  const Superquadric b = Box(Vector3d(0.05, 0.02, 0.02), Vector3d(0, 0.2, 0));
  const std::vector<Superquadric> apart = {a, b};
  const auto samples = SampleUnionSurface(apart, 4000, 3);
  ASSERT_NEAR(static_cast<double>(samples.size()), 4000.0, 40.0);
  int near_a = 0;
  for (const auto& p : samples) near_a += p.y() < 0.1 ? 1 : 0;
  EXPECT_NEAR(near_a, 2000, 120);  // binomial sd ~32
  // A part inside another adds no surface: all samples on the outer box, none inside a part.
  const std::vector<Superquadric> nested = {a, Box(Vector3d(0.01, 0.01, 0.01), Vector3d(0.01, 0, 0))};
  for (const auto& p : SampleUnionSurface(nested, 2000, 4)) {
    EXPECT_GE(InsideOutside(nested[1], p), 1.0);
    EXPECT_NEAR(InsideOutside(a, p), 1.0, 1e-6);
  }
  // One part: exactly the superquadric's own samples.
  EXPECT_EQ(SampleUnionSurface({a}, 100, 9), SampleSurfaceUniform(a, 100, 9));
}

TEST(PartsModel, ScoreOfAUnionAgainstItsTruth) {
  // The truth is one box; a model made of its two halves (overlapping a little) scores as well as
  // the box itself, and much better than either half alone.
  const Superquadric whole = Box(Vector3d(0.06, 0.02, 0.03), Vector3d(-0.3, 0.0, -0.16));
  const Superquadric left = Box(Vector3d(0.032, 0.02, 0.03), Vector3d(-0.328, 0.0, -0.16));
  const Superquadric right = Box(Vector3d(0.032, 0.02, 0.03), Vector3d(-0.272, 0.0, -0.16));
  const TrueShape truth = TrueShape::FromSuperquadric(whole, "box");
  FitScoreOptions o;
  const FitScore both = ScoreFitParts(truth, {left, right}, o);
  const FitScore half = ScoreFit(truth, left, o);
  // The seam's rounded edges (e = 0.2) leave a small groove: well under a millimetre.
  EXPECT_LT(both.chamfer_m, 0.0008);
  EXPECT_GT(both.iou, 0.95);
  EXPECT_GT(half.chamfer_m, 0.005);
  EXPECT_LT(both.size_error_max_m, 0.001);
  EXPECT_LT(both.center_error_m, 0.001);
  EXPECT_TRUE(std::isnan(both.axis_error_rad));
  // One part: ScoreFit exactly.
  EXPECT_EQ(ScoreFitParts(truth, {whole}, o).ToJson(), ScoreFit(truth, whole, o).ToJson());
}

TEST(PartsModel, ReadsPartsOrTheSingleModel) {
  const Superquadric a = Box(Vector3d(0.05, 0.02, 0.02), Vector3d(0, 0, 0));
  const Superquadric b = Box(Vector3d(0.01, 0.02, 0.03), Vector3d(0, 0.2, 0));
  nlohmann::json single = {{"superquadric", SuperquadricToJson(a)}};
  auto one = ModelPartsFromJson(single, "f.json");
  ASSERT_TRUE(one.ok());
  ASSERT_EQ(one->size(), 1u);
  nlohmann::json multi = single;
  multi["parts"] = {{{"superquadric", SuperquadricToJson(a)}}, {{"superquadric", SuperquadricToJson(b)}}};
  auto two = ModelPartsFromJson(multi, "f.json");
  ASSERT_TRUE(two.ok());
  ASSERT_EQ(two->size(), 2u);
  EXPECT_NEAR((*two)[1].size.x(), 0.01, 1e-12);
  multi["parts"][1]["superquadric"].erase("size");
  auto bad = ModelPartsFromJson(multi, "f.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("f.json: parts[1]: superquadric"), std::string::npos) << bad.status().message();
  multi["parts"] = 3;
  EXPECT_EQ(ModelPartsFromJson(multi, "f.json").status().code(), StatusCode::kInvalidInput);
}

}  // namespace
}  // namespace sq::parts_model_test
