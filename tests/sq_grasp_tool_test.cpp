#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "sq/eval/grasp_eval.h"
#include "sq/io/json_io.h"
#include "test_support.h"

namespace sq::sq_grasp_tool_test {
namespace {

std::string WriteModel(const std::string& dir, const std::string& name, const Superquadric& s) {
  const std::string path = dir + "/" + name;
  test::WriteText(path, nlohmann::json{{"superquadric", SuperquadricToJson(s)}, {"fit", {{"solver", "truth"}}}}.dump());
  return path;
}

Superquadric Bottle() { return test::UprightCylinder(0.03, 0.09, Vector3d(-0.3, 0.1, -0.1)); }

TEST(SqGraspTool, WritesTheGraspDocument) {
  const std::string dir = test::ScratchDir();
  const std::string model = WriteModel(dir, "fit.json", Bottle());
  const auto r = test::Run(test::ToolPath("sq-grasp") + " --robot " + test::IcubYamlPath() + " -q --mesh " + dir +
                           "/h.ply " + model + " -o " + dir + "/g.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto doc = nlohmann::json::parse(test::ReadText(dir + "/g.json"));
  ASSERT_TRUE(doc["best"].is_number_integer());
  ASSERT_EQ(doc["grasps"].size(), 2u);
  for (const auto& g : doc["grasps"]) {
    for (const char* key : {"hand", "position", "rotation", "quaternion_xyzw", "rpy", "axis_angle", "hand_ellipsoid",
                            "pregrasp", "cost", "status", "time_ms", "feasible", "constraints", "reachability"})
      EXPECT_TRUE(g.contains(key)) << key;
    EXPECT_EQ(g["position"].size(), 3u);
    EXPECT_EQ(g["axis_angle"].size(), 4u);
    EXPECT_TRUE(g["hand_ellipsoid"].contains("size"));
    EXPECT_TRUE(g["pregrasp"].contains("position"));
    EXPECT_TRUE(g["reachability"]["joints"].contains("elbow"));
    ASSERT_TRUE(g["reachability"]["joints_near_limit"].is_array());
    for (const auto& j : g["reachability"]["joints_near_limit"]) {
      EXPECT_TRUE(g["reachability"]["joints"].contains(j["name"].get<std::string>()));
      EXPECT_EQ(j["value_rad"].get<double>(), g["reachability"]["joints"][j["name"].get<std::string>()].get<double>());
      EXPECT_LE(j["margin_rad"].get<double>(), 5.0 * M_PI / 180.0 + 1e-12);
    }
    ASSERT_TRUE(g["pregrasp"].contains("reachability"));
    EXPECT_EQ(g["pregrasp"]["reachability"]["joint_angles_rad"].size(), 10u);
    EXPECT_TRUE(g["pregrasp"]["reachability"]["position_error_m"].is_number());
  }
  EXPECT_TRUE(doc["grasps"][doc["best"].get<int>()]["pregrasp"]["reachability"]["reachable"].get<bool>());
  const auto& best = doc["grasps"][doc["best"].get<int>()];
  EXPECT_TRUE(best["feasible"].get<bool>());
  EXPECT_TRUE(best["reachability"]["reachable"].get<bool>());
  // H's centre is near the bottle's axis (perpendicular to the palm normal, within 2 cm).
  EXPECT_LT(best["centre_offset_m"].get<double>(), 0.02);
  EXPECT_EQ(doc["superquadric"]["size"][2].get<double>(), 0.09);
  EXPECT_GT(test::ReadText(dir + "/h.ply").size(), 1000u);
  EXPECT_EQ(test::ReadText(dir + "/h.ply").rfind("ply", 0), 0u);
}

// Same input, same bytes; and a transformed input frame gives the same grasp, mapped.
TEST(SqGraspTool, DeterministicAndFrameAware) {
  const std::string dir = test::ScratchDir();
  const std::string model = WriteModel(dir, "fit.json", Bottle());
  const std::string cmd = test::ToolPath("sq-grasp") + " -q --robot " + test::IcubYamlPath() + " --hand right " + model;
  const auto a = test::Run(cmd), b = test::Run(cmd);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  auto strip = [](nlohmann::json d) {
    d.erase("time_ms");
    for (auto& g : d["grasps"]) {
      g.erase("time_ms");
      g.erase("solve_time_ms");
      g["reachability"].erase("time_ms");
      g["pregrasp"]["reachability"].erase("time_ms");
    }
    return d.dump();
  };
  EXPECT_EQ(strip(nlohmann::json::parse(a.out)), strip(nlohmann::json::parse(b.out)));

  // The camera frame: root_from_input maps it to the root; the model and plane are given in it.
  Isometry3d root_from_input = Isometry3d::Identity();
  root_from_input.linear() = RotationFromRpy(Vector3d(-M_PI / 2, 0.0, -M_PI / 2));
  root_from_input.translation() = Vector3d(-0.05, 0.0, 0.25);
  const Isometry3d input_from_root = root_from_input.inverse();
  Superquadric in = Bottle();
  in.center = input_from_root * in.center;
  in.rotation = input_from_root.linear() * in.rotation;
  const std::string model_in = WriteModel(dir, "fit_in.json", in);
  const Vector3d n_in = input_from_root.linear() * Vector3d::UnitZ();
  const double d_in = 0.19 + Vector3d::UnitZ().dot(root_from_input.translation());
  std::string m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m += (m.empty() ? "" : ",") + std::to_string(root_from_input.matrix()(r, c));
  char plane[200];
  std::snprintf(plane, sizeof plane, "%.12g,%.12g,%.12g,%.12g", n_in.x(), n_in.y(), n_in.z(), d_in);
  const auto t = test::Run(test::ToolPath("sq-grasp") + " -q --robot " + test::IcubYamlPath() +
                           " --hand right --root-from-input " + m + " --plane " + plane + " " + model_in);
  ASSERT_EQ(t.exit_code, 0) << t.err;
  const auto root_doc = nlohmann::json::parse(a.out), in_doc = nlohmann::json::parse(t.out);
  EXPECT_EQ(in_doc["frame"], "input");
  const auto& pr = root_doc["grasps"][0]["position"];
  const auto& pin = in_doc["grasps"][0]["root"]["position"];
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(pin[i].get<double>(), pr[i].get<double>(), 2e-3);
  const Vector3d p_input(in_doc["grasps"][0]["position"][0], in_doc["grasps"][0]["position"][1],
                         in_doc["grasps"][0]["position"][2]);
  const Vector3d p_back = root_from_input * p_input;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(p_back[i], pin[i].get<double>(), 1e-6);

  // --viewpoint is in the input frame too: the same camera given in either frame, the same grasp.
  const Vector3d eye_root(-0.05, 0.0, 0.33), eye_in = input_from_root * eye_root;
  char eye[200];
  std::snprintf(eye, sizeof eye, "%.12g,%.12g,%.12g", eye_in.x(), eye_in.y(), eye_in.z());
  const auto vr = test::Run(cmd + " --viewpoint -0.05,0,0.33");
  const auto vi =
      test::Run(test::ToolPath("sq-grasp") + " -q --robot " + test::IcubYamlPath() +
                " --hand right --root-from-input " + m + " --plane " + plane + " --viewpoint " + eye + " " + model_in);
  ASSERT_EQ(vr.exit_code, 0) << vr.err;
  ASSERT_EQ(vi.exit_code, 0) << vi.err;
  const auto vr_doc = nlohmann::json::parse(vr.out), vi_doc = nlohmann::json::parse(vi.out);
  ASSERT_TRUE(vr_doc["grasps"][0].contains("viewpoint"));
  EXPECT_FALSE(root_doc["grasps"][0].contains("viewpoint"));
  EXPECT_NEAR(vr_doc["grasps"][0]["viewpoint"]["palm_normal_angle_rad"].get<double>(),
              vi_doc["grasps"][0]["viewpoint"]["palm_normal_angle_rad"].get<double>(), 1e-3);
  EXPECT_EQ(vr_doc["grasps"][0]["viewpoint"]["aligned"], vi_doc["grasps"][0]["viewpoint"]["aligned"]);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(vi_doc["grasps"][0]["root"]["position"][i].get<double>(),
                vr_doc["grasps"][0]["position"][i].get<double>(), 2e-3);
}

TEST(SqGraspTool, BadInputsGiveExitCodesAndMessages) {
  const std::string dir = test::ScratchDir();
  const std::string tool = test::ToolPath("sq-grasp");
  const std::string model = WriteModel(dir, "fit.json", Bottle());
  // No --robot: usage.
  EXPECT_EQ(test::Run(tool + " " + model).exit_code, 2);
  EXPECT_EQ(test::Run(tool + " --robot " + test::IcubYamlPath() + " --bogus " + model).exit_code, 2);
  {
    const auto v = test::Run(tool + " --robot " + test::IcubYamlPath() + " --viewpoint 1,2 " + model);
    EXPECT_EQ(v.exit_code, 2);
    EXPECT_NE(v.err.find("--viewpoint"), std::string::npos) << v.err;
    const auto c =
        test::Run(tool + " --robot " + test::IcubYamlPath() + " --viewpoint -0.05,0,0.33 --view-cone 0 " + model);
    EXPECT_EQ(c.exit_code, 2);
    EXPECT_NE(c.err.find("--view-cone"), std::string::npos) << c.err;
  }
  // Zero-normal plane.
  auto r = test::Run(tool + " --robot " + test::IcubYamlPath() + " --plane 0,0,0,1 " + model);
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("normal"), std::string::npos) << r.err;
  // A robot file that needs a plane but has none, and none given.
  std::string text = test::ReadText(test::IcubYamlPath());
  text.replace(text.find("  plane: [0, 0, 1, 0.19]"), std::string("  plane: [0, 0, 1, 0.19]").size(), "");
  test::WriteText(dir + "/noplane.yaml", text);
  r = test::Run(tool + " --robot " + dir + "/noplane.yaml " + model);
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("no support plane"), std::string::npos) << r.err;
  // Malformed YAML names the field.
  std::string bad = test::ReadText(test::IcubYamlPath());
  bad.replace(bad.find("size: [0.03, 0.06, 0.03]"), 24, "size: [0.03, 0.06]");
  test::WriteText(dir + "/bad.yaml", bad);
  r = test::Run(tool + " --robot " + dir + "/bad.yaml " + model);
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("bad.yaml: hands.right.ellipsoid.size: expected 3 numbers"), std::string::npos) << r.err;
  // Outside the workspace.
  Superquadric far = Bottle();
  far.center = Vector3d(3.0, 0.0, 0.0);
  r = test::Run(tool + " --robot " + test::IcubYamlPath() + " " + WriteModel(dir, "far.json", far) + " -o " + dir +
                "/x.json");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_FALSE(test::FileExists(dir + "/x.json"));
  // Not JSON.
  test::WriteText(dir + "/junk.json", "{ nope");
  EXPECT_EQ(test::Run(tool + " --robot " + test::IcubYamlPath() + " " + dir + "/junk.json").exit_code, 3);
  // Infeasible: the object on a table so high that no hand may go above it: exit 4, JSON says why.
  Superquadric high = Bottle();
  high.center = Vector3d(-0.3, 0.1, 0.3);
  r = test::Run(tool + " --robot " + test::IcubYamlPath() + " --plane 0,0,1,-0.25 " +
                WriteModel(dir, "high.json", high) + " -o " + dir + "/inf.json");
  EXPECT_EQ(r.exit_code, 4) << r.err;
  const auto doc = nlohmann::json::parse(test::ReadText(dir + "/inf.json"));
  EXPECT_TRUE(doc["best"].is_null());
  EXPECT_NE(doc["message"].get<std::string>().find("no feasible grasp"), std::string::npos);
}

}  // namespace
}  // namespace sq::sq_grasp_tool_test
