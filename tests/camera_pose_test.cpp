// root_from_camera from a table, from the iCub's eye chain and from a calibration file
// (sq/grasp/camera_pose.h), and sq-grasp's options that use them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "sq/grasp/camera_pose.h"
#include "sq/grasp/robot.h"
#include "sq/io/json_io.h"
#include "test_support.h"

namespace sq::camera_pose_test {
namespace {

double AngleBetween(const Matrix3d& a, const Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

// A camera over the iCub table: behind the waist, 0.53 m above the table (z = -0.19 m), looking
// forward (-x) and 33 degrees down, rolled 4 degrees about its optical axis.
Isometry3d TrueRootFromCamera() {
  // Optical frame looking along -x, level: x_cam = +y root (right), y_cam = -z (down), z_cam = -x.
  Matrix3d level;
  level.col(0) = Vector3d::UnitY();
  level.col(1) = -Vector3d::UnitZ();
  level.col(2) = -Vector3d::UnitX();
  const double pitch = 33.0 * M_PI / 180.0, roll = 4.0 * M_PI / 180.0;
  Isometry3d t = Isometry3d::Identity();
  t.linear() = level * Eigen::AngleAxisd(-pitch, Vector3d::UnitX()).toRotationMatrix() *
               Eigen::AngleAxisd(roll, Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Vector3d(0.38, 0.04, 0.34);
  return t;
}

Plane PlaneInCamera(const Plane& root_plane, const Isometry3d& root_from_camera) {
  const Vector3d n = root_from_camera.linear().transpose() * root_plane.normal;
  return {n, root_plane.offset + root_plane.normal.dot(root_from_camera.translation())};
}

TEST(CameraPose, TableAndHeightGiveTheTrueTransform) {
  const Isometry3d truth = TrueRootFromCamera();
  const Plane table_root{Vector3d::UnitZ(), 0.19};
  TablePlacement p;
  p.table_camera = PlaneInCamera(table_root, truth);
  p.table_root = table_root;
  p.view_direction_root = -Vector3d::UnitX();
  const Vector3d object_root(-0.3, 0.01, -0.14);
  p.anchor_camera = truth.inverse() * object_root;
  p.anchor_root = Vector3d(-0.3, 0.01, 5.0);  // the height is ignored
  auto got = RootFromCameraOnTable(p);
  ASSERT_TRUE(got.ok()) << got.status().message();
  EXPECT_LT((got->translation() - truth.translation()).norm(), 1e-3);
  EXPECT_LT(AngleBetween(got->linear(), truth.linear()), 0.1 * M_PI / 180.0);
  EXPECT_LT((got->translation() - truth.translation()).norm(), 1e-9);  // exact, in fact
  // The seen table is the robot's: every point of it lands at z = -0.19.
  const Vector3d on_table = p.table_camera.normal * -p.table_camera.offset;
  EXPECT_NEAR((*got * on_table).z(), -0.19, 1e-9);

  // Another robot's up (y) and forward (z): the same construction.
  TablePlacement q = p;
  q.table_root = Plane{Vector3d::UnitY(), 0.7};
  q.view_direction_root = Vector3d::UnitZ();
  q.anchor_root = Vector3d(0.1, 0.0, 0.4);
  auto other = RootFromCameraOnTable(q);
  ASSERT_TRUE(other.ok());
  EXPECT_NEAR((other->linear() * p.table_camera.normal - Vector3d::UnitY()).norm(), 0.0, 1e-9);
  const Vector3d axis = other->linear() * Vector3d::UnitZ();
  EXPECT_NEAR(axis.x(), 0.0, 1e-9);  // the optical axis heads along +z on the table
  EXPECT_GT(axis.z(), 0.5);
  const Vector3d anchor = *other * q.anchor_camera;
  EXPECT_NEAR(anchor.x(), 0.1, 1e-9);
  EXPECT_NEAR(anchor.z(), 0.4, 1e-9);

  // A camera looking straight down: its image's up is the heading.
  TablePlacement down = p;
  down.table_camera = Plane{-Vector3d::UnitZ(), 0.6};
  auto d = RootFromCameraOnTable(down);
  ASSERT_TRUE(d.ok());
  EXPECT_NEAR((d->linear() * -Vector3d::UnitY() - -Vector3d::UnitX()).norm(), 0.0, 1e-9);
  EXPECT_NEAR(d->translation().z(), -0.19 + 0.6, 1e-9);

  TablePlacement bad = p;
  bad.view_direction_root = Vector3d::UnitZ();
  EXPECT_EQ(RootFromCameraOnTable(bad).status().code(), StatusCode::kInvalidInput);
  // A plane whose normal points away from the camera (PCL's tutorial plane of the mug scene,
  // d = -0.5288) would put the camera under the table: refused.
  TablePlacement flipped = p;
  flipped.table_camera = p.table_camera.Flipped();
  auto f = RootFromCameraOnTable(flipped);
  EXPECT_EQ(f.status().code(), StatusCode::kInvalidInput);
  EXPECT_NE(f.status().message().find("not above the table"), std::string::npos) << f.status().message();
}

// The iKin iCubEye v2 chain at zero joints, read off its table by hand: up 0.032 (torso pitch's a),
// forward 0.0055 (torso roll's d), up 0.2233 (torso yaw's d) and 0.0095 (neck pitch's a), forward
// 0.0509 and up 0.08205 (neck yaw's a and d), sideways 0.034 (eyes tilt's d: the left eye at -y);
// the optical frame level and looking forward (x_cam = +y, y_cam = -z, z_cam = -x).
TEST(CameraPose, IcubEyesAtZeroJoints) {
  auto robot = ReadRobotFile(test::IcubYamlPath());
  ASSERT_TRUE(robot.ok()) << robot.status().message();
  ASSERT_EQ(robot->eyes.size(), 2u);
  Matrix3d optical;
  optical.col(0) = Vector3d::UnitY();
  optical.col(1) = -Vector3d::UnitZ();
  optical.col(2) = -Vector3d::UnitX();
  for (const auto& [eye, y] : {std::pair<std::string, double>{"left", -0.034}, {"right", 0.034}}) {
    auto pose = RootFromEye(*robot, eye, Eigen::VectorXd::Zero(8));
    ASSERT_TRUE(pose.ok()) << pose.status().message();
    EXPECT_LT(AngleBetween(pose->linear(), optical), 1e-9) << eye << "\n" << pose->matrix();
    const Vector3d expected(-(0.0055 + 0.0509), y, 0.032 + 0.2233 + 0.0095 + 0.08205);
    EXPECT_LT((pose->translation() - expected).norm(), 1e-9) << eye << "\n" << pose->matrix();
  }
  // Tilting the eyes down 20 degrees turns the optical axis 20 degrees below the horizon.
  Eigen::VectorXd q = Eigen::VectorXd::Zero(8);
  q[6] = -20.0 * M_PI / 180.0;
  auto tilted = RootFromEye(*robot, "left", q);
  ASSERT_TRUE(tilted.ok());
  const Vector3d axis = tilted->linear().col(2);
  EXPECT_NEAR(std::asin(-axis.z()) * 180.0 / M_PI, 20.0, 1e-6);
  q[6] = -40.0 * M_PI / 180.0;  // beyond -35
  EXPECT_EQ(RootFromEye(*robot, "left", q).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(RootFromEye(*robot, "left", Eigen::VectorXd::Zero(6)).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(RootFromEye(*robot, "middle", Eigen::VectorXd::Zero(8)).status().code(), StatusCode::kInvalidArgument);
}

TEST(CameraPose, CalibrationFiles) {
  const Isometry3d truth = TrueRootFromCamera();
  std::string rows, json = "{\"root_from_camera\": [";
  char buf[64];
  for (int r = 0; r < 4; ++r) {
    json += r ? ", [" : "[";
    for (int c = 0; c < 4; ++c) {
      std::snprintf(buf, sizeof buf, "%.17g", truth.matrix()(r, c));
      if (r < 3) rows += std::string(buf) + (c < 3 ? " " : "\n");
      json += std::string(c ? ", " : "") + buf;
    }
    json += "]";
  }
  json += "]}";
  for (const std::string& text : {rows, json, rows + "0 0 0 1\n"}) {
    auto got = ParseRootFromCamera(text, "calib");
    ASSERT_TRUE(got.ok()) << got.status().message() << "\n" << text;
    EXPECT_LT((got->matrix() - truth.matrix()).norm(), 1e-12);
  }
  EXPECT_EQ(ParseRootFromCamera("1 2 3", "c").status().code(), StatusCode::kInvalidInput);
  EXPECT_EQ(ParseRootFromCamera("1 0 0 0 0 2 0 0 0 0 1 0", "c").status().code(), StatusCode::kInvalidInput);
  EXPECT_EQ(ParseRootFromCamera("{\"pose\": 1}", "c").status().code(), StatusCode::kInvalidInput);
  EXPECT_NE(ParseRootFromCamera("1 0 0 x 0 1 0 0 0 0 1 0", "c").status().message().find("'x'"), std::string::npos);
}

// sq-grasp --root-from-table on a camera-frame model and table: the transform is the true one and
// the grasp the same as in the root frame; --root-from-input FILE gives the same.
TEST(CameraPose, SqGraspRootFromTableAndFile) {
  const std::string dir = test::ScratchDir();
  const Isometry3d truth = TrueRootFromCamera();
  const Isometry3d camera_from_root = truth.inverse();
  Superquadric s = test::UprightCylinder(0.03, 0.06, Vector3d(-0.3, 0.0, -0.13));
  s.center = camera_from_root * s.center;
  s.rotation = camera_from_root.linear() * s.rotation;
  test::WriteText(dir + "/fit.json", nlohmann::json{{"superquadric", SuperquadricToJson(s)}}.dump());
  const Plane t = PlaneInCamera(Plane{Vector3d::UnitZ(), 0.19}, truth);
  test::WriteText(dir + "/table.json", nlohmann::json{{"plane", {t.normal.x(), t.normal.y(), t.normal.z(), t.offset}}}.dump());
  const std::string base = test::ToolPath("sq-grasp") + " -q --robot " + test::IcubYamlPath() + " --table " + dir +
                           "/table.json " + dir + "/fit.json";
  const auto r = test::Run(base + " --root-from-table");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  ASSERT_EQ(doc["frame"], "input");
  Eigen::Matrix4d m;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) m(i, j) = doc["root_from_input"][i][j].get<double>();
  EXPECT_LT((m - truth.matrix()).norm(), 1e-6) << m;
  ASSERT_TRUE(doc["best"].is_number_integer());
  const auto& best = doc["grasps"][doc["best"].get<int>()];
  EXPECT_TRUE(best["feasible"].get<bool>());
  EXPECT_TRUE(best["reachability"]["reachable"].get<bool>());

  std::string rows;
  char buf[40];
  for (int i = 0; i < 16; ++i) {
    std::snprintf(buf, sizeof buf, "%.17g%s", truth.matrix()(i / 4, i % 4), i % 4 == 3 ? "\n" : " ");
    rows += buf;
  }
  test::WriteText(dir + "/root_from_camera.txt", rows);
  const auto f = test::Run(base + " --root-from-input " + dir + "/root_from_camera.txt");
  ASSERT_EQ(f.exit_code, 0) << f.err;
  const auto fdoc = nlohmann::json::parse(f.out);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(fdoc["grasps"][fdoc["best"].get<int>()]["position"][i].get<double>(), best["position"][i].get<double>(),
                1e-6);

  // Usage errors: two frame sources; no table for --root-from-table; a missing file.
  EXPECT_EQ(test::Run(base + " --root-from-table --head-joints 0,0,0,0,0,0,0,0").exit_code, 2);
  EXPECT_EQ(test::Run(test::ToolPath("sq-grasp") + " -q --robot " + test::IcubYamlPath() + " --root-from-table " + dir +
                      "/fit.json").exit_code, 2);
  EXPECT_NE(test::Run(base + " --root-from-input " + dir + "/none.txt").exit_code, 0);
  EXPECT_EQ(test::Run(base + " --root-from-input 1,0,0").exit_code, 2);
  // --head-joints: the model and table seen by the right eye with the eyes tilted 25 degrees down.
  auto robot = ReadRobotFile(test::IcubYamlPath());
  ASSERT_TRUE(robot.ok());
  Eigen::VectorXd q = Eigen::VectorXd::Zero(8);
  q[6] = -25.0 * M_PI / 180.0;
  auto eye = RootFromEye(*robot, "right", q);
  ASSERT_TRUE(eye.ok());
  Superquadric e = test::UprightCylinder(0.03, 0.06, Vector3d(-0.3, 0.0, -0.13));
  e.center = eye->inverse() * e.center;
  e.rotation = eye->linear().transpose() * e.rotation;
  test::WriteText(dir + "/fit_eye.json", nlohmann::json{{"superquadric", SuperquadricToJson(e)}}.dump());
  const Plane te = PlaneInCamera(Plane{Vector3d::UnitZ(), 0.19}, *eye);
  char plane[160];
  std::snprintf(plane, sizeof plane, "%.12g,%.12g,%.12g,%.12g", te.normal.x(), te.normal.y(), te.normal.z(), te.offset);
  const auto h = test::Run(test::ToolPath("sq-grasp") + " -q --robot " + test::IcubYamlPath() + " --plane " + plane +
                           " --head-joints 0,0,0,0,0,0,-25,0 --eye right " + dir + "/fit_eye.json");
  ASSERT_EQ(h.exit_code, 0) << h.err;
  const auto hdoc = nlohmann::json::parse(h.out);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(hdoc["root_from_input"][i][j].get<double>(), eye->matrix()(i, j), 1e-9);
  EXPECT_TRUE(hdoc["grasps"][hdoc["best"].get<int>()]["reachability"]["reachable"].get<bool>());
  EXPECT_EQ(test::Run(base + " --head-joints 0,0,0").exit_code, 2);
}


TEST(CameraPose, RobotFileBlocksAreCheckedByPath) {
  const std::string text = test::ReadText(test::IcubYamlPath());
  auto robot = ParseRobotYaml(text, "r.yaml");
  ASSERT_TRUE(robot.ok());
  ASSERT_TRUE(robot->placement_object_root.has_value());
  EXPECT_LT((*robot->placement_object_root - Vector3d(-0.3, 0, -0.19)).norm(), 1e-12);
  EXPECT_LT((robot->placement_view_direction_root - Vector3d(-1, 0, 0)).norm(), 1e-12);
  EXPECT_EQ(robot->eyes.at("left").NumJoints(), 8);
  const auto edited = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    const auto at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) t.replace(at, from.size(), to);
    return ParseRobotYaml(t, "r.yaml");
  };
  auto a = edited("object_position: [-0.3, 0, -0.19]", "object_position: [-0.3, 0]");
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.status().message().find("r.yaml: placement.object_position"), std::string::npos) << a.status().message();
  auto b = edited("view_direction: [-1, 0, 0]", "view_direction: [0, 0, 0]");
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.status().message().find("placement.view_direction"), std::string::npos) << b.status().message();
  auto c = edited("{name: eyes_tilt,   a: 0,       d: -0.034", "{name: eyes_tilt,   a: zz,      d: -0.034");
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("eyes.left.joints[6].a"), std::string::npos) << c.status().message();
}

}  // namespace
}  // namespace sq::camera_pose_test
