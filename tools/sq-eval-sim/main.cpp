// sq-eval-sim: the subcommand of sq-eval that runs MuJoCo (simulate), in its own program so that
// sq-eval itself does not load the physics engine (tools/sq-eval/main.cpp runs this one for
// `sq-eval simulate`). Call it as `sq-eval simulate ...` or as `sq-eval-sim simulate ...`.
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <iostream>

#include "cli.h"
#include "sq/io/cloud_io.h"
#include "sq/io/file_io.h"
#include "sq/io/json_io.h"
#include "sq/sim/grasp_trial.h"
#include "tool_io.h"

namespace {

using namespace sq;
using namespace sq::cli;

const char* kSubcommands =
    "Subcommands:\n"
    "  simulate   a grasp-and-lift trial of one sq-grasp candidate on the scene's true object in MuJoCo\n";

Expected<Isometry3d> PoseFromJson(const nlohmann::json& j, const std::string& context) {
  auto p = JsonNumbers(j, "position", 3, context);
  if (!p.ok()) return p.status();
  auto r = JsonMatrix3(j, "rotation", context);
  if (!r.ok()) return r.status();
  if (!IsRotation(*r, 1e-4)) return InvalidInput(context + ".rotation: not a rotation matrix");
  Isometry3d t = Isometry3d::Identity();
  t.linear() = NearestRotation(*r);
  t.translation() = Vector3d(*p);
  return t;
}

// The candidate to simulate: its index, or -1 (exit 4) when the document has none.
Expected<int> ChooseCandidate(const nlohmann::json& doc, const std::string& which, const std::string& name) {
  if (!doc.is_object() || !doc.contains("grasps") || !doc["grasps"].is_array())
    return InvalidInput(name + ": grasps: missing (not an sq-grasp result?)");
  const int count = static_cast<int>(doc["grasps"].size());
  if (which == "best") {
    const int best = doc.contains("best") && doc["best"].is_number_integer() ? doc["best"].get<int>() : -1;
    return best >= 0 && best < count ? best : -1;
  }
  char* end = nullptr;
  const long n = std::strtol(which.c_str(), &end, 10);
  if (which.empty() || *end != '\0' || n < 0) return InvalidArgument("--candidate: expected best or an index >= 0, got '" + which + "'");
  if (n >= count)
    return InvalidInput(name + ": candidate " + which + " asked for, the document has " + std::to_string(count));
  return static_cast<int>(n);
}

// Each frame of the trial as DIR/<frame>.png, drawn by `sq-eval-report render` from the object's
// vertices (DIR/<frame>_object.ply, a cloud), the hand's solids (DIR/<frame>_hand.json, a
// multi-part model) and the truth file's table.
Status WriteFrames(const std::vector<TrialFrame>& frames, const std::string& dir, const std::string& truth_path) {
  if (mkdir(dir.c_str(), 0777) != 0 && errno != EEXIST) return IoError(dir + ": cannot create (" + std::strerror(errno) + ")");
  for (const auto& f : frames) {
    const std::string base = dir + "/" + f.name;
    PointCloud cloud;
    cloud.points = f.object_points;
    cloud.width = static_cast<std::uint32_t>(cloud.points.size());
    cloud.frame = "root";
    SQ_RETURN_IF_ERROR(WriteCloud(cloud, base + "_object.ply"));
    nlohmann::json parts = nlohmann::json::array();
    for (const auto& s : f.hand_parts) parts.push_back({{"superquadric", SuperquadricToJson(s)}});
    SQ_RETURN_IF_ERROR(WriteJsonFile({{"parts", parts}}, base + "_hand.json"));
    Vector3d centre = Vector3d::Zero();
    for (const auto& p : f.object_points) centre += p;
    centre /= std::max<std::size_t>(1, f.object_points.size());
    const std::string target = std::to_string(centre.x()) + "," + std::to_string(centre.y()) + "," + std::to_string(centre.z());
    // sq-eval-report draws with OpenCV, which this program does not load.
    const Expected<int> code = RunSibling({"sq-eval-report", "render", "-q", "--cloud", base + "_object.ply", "--fit",
                                           base + "_hand.json", "--truth", truth_path, "--target", target, "-o", base + ".png"});
    if (!code.ok()) return code.status();
    if (*code != 0) return IoError(base + ".png: sq-eval-report render failed (exit " + std::to_string(*code) + ")");
  }
  return Status::Ok();
}

int RunSimulate(int argc, char** argv) {
  OptionTable t({"sq-eval simulate", "--truth TRUTH.json --grasp GRASP.json --robot ROBOT.yaml [options] [-o OUT.json]",
                 "Simulates one candidate of an sq-grasp result in MuJoCo: the scene's true object (convex pieces) "
                 "rests on the table; the robot file's floating hand (hand_model) starts at the pregrasp, moves along "
                 "the approach to the grasp pose, closes its digits under their effort limits, lifts and holds. Success: "
                 "the object rises with the hand and slips at most --max-slip. Exit 0 whether or not it held.",
                 "sq-eval simulate --truth t.json --grasp grasp.json --robot robot/icub.yaml -o sim.json"});
  std::string truth_path, grasp_path, robot_path, candidate = "best", output = "-";
  GraspTrialOptions o;
  int slabs = 4;
  t.String("truth", 0, "FILE", "truth file from 'sq-eval scene' (required)", &truth_path);
  t.String("grasp", 0, "FILE", "sq-grasp result (required)", &grasp_path);
  t.String("robot", 0, "FILE", "robot file with a hand_model for the candidate's hand (required)", &robot_path);
  t.String("candidate", 0, "best|N", "the candidate: the document's best, or its index", &candidate);
  t.Double("density", 0, "KG_M3", "object density (mass = volume x density)", &o.density_kg_m3, 1.0, 100000.0);
  t.Double("friction", 0, "MU", "sliding friction of every contact", &o.friction, 0.0, 10.0);
  t.Double("lift", 0, "M", "how far the hand lifts", &o.lift_height_m, 0.0, 1.0);
  t.Double("hold", 0, "S", "how long the lifted hand holds", &o.hold_time_s, 0.0, 60.0);
  t.Double("max-slip", 0, "M", "largest motion of the object in the hand frame for a success", &o.max_slip_m, 0.0, 1.0);
  t.Double("timestep", 0, "S", "simulation time step", &o.timestep_s, 1e-5, 0.01);
  t.Int("noslip", 0, "N", "iterations of MuJoCo's noslip solver (0: MuJoCo's soft friction alone)", &o.noslip_iterations, 0, 100);
  t.Int("slabs", 0, "N", "convex slabs of a mesh without collision_vhacd.obj beside it", &slabs, 1, 64);
  std::string frames_dir;
  t.String("frames", 0, "DIR", "also draw the trial before closing, closed and lifted: DIR/<frame>.png (runs sq-eval-report)",
           &frames_dir);
  t.Output(&output);
  auto parsed = t.Parse(argc, argv, 0);
  if (parsed.exit_now) return parsed.exit_code;
  o.record_frames = !frames_dir.empty();
  if (truth_path.empty() || grasp_path.empty() || robot_path.empty())
    return Fail(InvalidArgument("--truth, --grasp and --robot are required"));
  auto scene = SimSceneFromTruthFile(truth_path, slabs);
  if (!scene.ok()) return Fail(scene.status());
  auto doc = ReadJsonFile(grasp_path);
  if (!doc.ok()) return Fail(doc.status());
  const std::string gname = DisplayName(grasp_path);
  auto index = ChooseCandidate(*doc, candidate, gname);
  if (!index.ok()) return Fail(index.status());
  if (*index < 0) return Fail(Infeasible(gname + ": no candidate to simulate (best is -1)"));
  const nlohmann::json& c = (*doc)["grasps"][*index];
  const std::string ctx = gname + ": grasps[" + std::to_string(*index) + "]";
  auto grasp = PoseFromJson(c, ctx);
  if (!grasp.ok()) return Fail(grasp.status());
  if (!c.contains("pregrasp")) return Fail(InvalidInput(ctx + ".pregrasp: missing"));
  auto pregrasp = PoseFromJson(c["pregrasp"], ctx + ".pregrasp");
  if (!pregrasp.ok()) return Fail(pregrasp.status());
  const std::string hand_name = c.value("hand", std::string());
  auto hand = ReadHandModel(robot_path, hand_name);
  if (!hand.ok()) return Fail(hand.status());
  auto result = RunGraspTrial(*scene, *hand, *pregrasp, *grasp, o);
  if (!result.ok()) return Fail(result.status());
  nlohmann::json sim = result->ToJson();
  sim["candidate"] = *index;
  sim["hand"] = hand_name;
  sim["object"] = scene->object.name;
  sim["decomposition"] = scene->object.decomposition;
  sim["pieces"] = scene->object.pieces.size();
  sim["density_kg_m3"] = o.density_kg_m3;
  sim["friction"] = o.friction;
  const nlohmann::json out = {{"truth", DisplayName(truth_path)}, {"grasp", gname}, {"robot", DisplayName(robot_path)},
                              {"simulation", sim}};
  Info(scene->object.name + ": " + hand_name + " hand, candidate " + std::to_string(*index) + ": " + result->outcome +
       ", lift " + std::to_string(result->lift_m) + " m, slip " + std::to_string(result->slip_m) + " m, " +
       std::to_string(result->time_ms) + " ms");
  if (!frames_dir.empty())
    if (Status s = WriteFrames(result->frames, frames_dir, truth_path); !s.ok()) return Fail(s);
  if (Status s = WriteJsonFile(out, output); !s.ok()) return Fail(s);
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  return RunTool("sq-eval", [&]() -> int {
    if (argc < 2 || std::strcmp(argv[1], "-h") == 0 || std::strcmp(argv[1], "--help") == 0) {
      std::cout << "Usage: sq-eval-sim SUBCOMMAND [options]\n\nThe MuJoCo subcommand of sq-eval.\n\n" << kSubcommands << "\n"
                << ExitCodeHelp();
      return argc < 2 ? kExitUsage : kExitOk;
    }
    if (auto code = RunSubcommand(argc, argv, {{"simulate", RunSimulate}})) return *code;
    std::cerr << "sq-eval-sim: unknown subcommand '" << argv[1] << "'\n" << kSubcommands;
    return kExitUsage;
  });
}
