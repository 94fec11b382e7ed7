#include "sq/io/json_io.h"

#include <gtest/gtest.h>

namespace sq::json_io_test {
namespace {

TEST(JsonIo, SuperquadricRoundTripKeepsTheContractFields) {
  Superquadric s;
  s.size = Vector3d(0.03, 0.04, 0.05);
  s.epsilon = Eigen::Vector2d(0.4, 1.2);
  s.center = Vector3d(-0.3, 0.1, -0.1);
  s.rotation = RotationFromRpy(Vector3d(0.1, -0.2, 0.7));
  const nlohmann::json j = SuperquadricToJson(s);
  for (const char* key : {"size", "epsilon", "center", "rotation", "quaternion_xyzw", "rpy"}) EXPECT_TRUE(j.contains(key)) << key;
  auto back = SuperquadricFromJson(j, "t");
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_TRUE(back->rotation.isApprox(s.rotation, 1e-12));
  EXPECT_TRUE(back->size.isApprox(s.size));
  // The quaternion alone, or rpy alone, give the same rotation.
  nlohmann::json q = j;
  q.erase("rotation");
  EXPECT_TRUE(SuperquadricFromJson(q, "t")->rotation.isApprox(s.rotation, 1e-9));
  q.erase("quaternion_xyzw");
  EXPECT_TRUE(SuperquadricFromJson(q, "t")->rotation.isApprox(s.rotation, 1e-9));
}

TEST(JsonIo, InvalidDocumentsNameTheField) {
  nlohmann::json j = SuperquadricToJson(Superquadric());
  j["size"][1] = -0.1;
  auto neg = SuperquadricFromJson(j, "fit.json: superquadric");
  ASSERT_FALSE(neg.ok());
  EXPECT_NE(neg.status().message().find("size[1]"), std::string::npos) << neg.status().message();
  j = SuperquadricToJson(Superquadric());
  j["epsilon"] = {0.5, 2.5};
  EXPECT_NE(SuperquadricFromJson(j, "x").status().message().find("epsilon[1]"), std::string::npos);
  j = SuperquadricToJson(Superquadric());
  j["rotation"][0][0] = 2.0;
  EXPECT_FALSE(SuperquadricFromJson(j, "x").ok());
  j.erase("center");
  EXPECT_NE(SuperquadricFromJson(j, "x").status().message().find("center: missing"), std::string::npos);

  EXPECT_FALSE(PlaneFromJson(nlohmann::json::parse(R"({"plane": [0, 0, 0, 1]})"), "p").ok());
  auto plane = PlaneFromJson(nlohmann::json::parse(R"({"plane": [0, 0, 2, 0.38]})"), "p");
  ASSERT_TRUE(plane.ok());
  EXPECT_NEAR(plane->offset, 0.19, 1e-12);
  EXPECT_NEAR(plane->SignedDistance(Vector3d(0, 0, 0)), 0.19, 1e-12);
}

TEST(JsonIo, MalformedTextIsAnInputErrorNotAnException) {
  EXPECT_EQ(ParseJson("{\"a\": ", "x.json").status().code(), StatusCode::kInvalidInput);
  // Found by fuzzing: a number too large for a double threw out_of_range past the parser.
  EXPECT_EQ(ParseJson("22200000000000000000000000000E0000000000000000000000000000000000000529766959", "x.json").status().code(),
            StatusCode::kInvalidInput);
}

}  // namespace
}  // namespace sq::json_io_test
