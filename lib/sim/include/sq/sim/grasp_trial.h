// The physics judge: a grasp-and-lift trial in MuJoCo (docs/method.md, "Simulated grasp and
// lift"). The true object rests on the table; a floating hand (HandModel) starts at the
// pregrasp, moves along the approach to the grasp pose, closes its digits under their effort
// limits, lifts and holds. The model is built in memory (an MJCF document loaded through MuJoCo's
// virtual file system): nothing is written to disk.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sq/core/geometry.h"
#include "sq/core/mesh.h"
#include "sq/core/plane.h"
#include "sq/core/status.h"
#include "sq/core/superquadric.h"
#include "sq/grasp/hand_model.h"

namespace sq {

// The object as convex pieces in the world frame (MuJoCo collides convex hulls).
struct SimObject {
  std::string name;
  std::vector<TriangleMesh> pieces;  // world frame; each piece is collided as its convex hull
  std::string decomposition;         // "superquadric", "vhacd", "slabs"
  // The object's mass: mass_kg when > 0 (the pieces' density scaled to it), else density_kg_m3 when
  // > 0, else GraspTrialOptions::density_kg_m3; mass_source says where the number comes from.
  double mass_kg = 0.0;
  double density_kg_m3 = 0.0;
  std::string mass_source;
};

// The physical mass of a known object (ObjectMass): the catalogue of `sq-eval scene --object` by name,
// or the YCB model.urdf beside a mesh. Every entry names its source.
struct ObjectMass {
  double mass_kg = 0.0;        // > 0: this mass
  double density_kg_m3 = 0.0;  // > 0: this density (mass = the pieces' volume x density)
  std::string source;
};
// The catalogue objects' masses (bottle, cereal_box, ball, mug, sponge, toy_car); nullopt for another name.
std::optional<ObjectMass> CatalogueObjectMass(const std::string& name);
// `<mass value="...">` of the URDF at `urdf_path` (YCB's model.urdf); nullopt when the file is absent
// or has no mass.
std::optional<ObjectMass> UrdfObjectMass(const std::string& urdf_path);

// A superquadric with exponents in (0, 2) is convex: one piece, meshed with grid_per_face.
SimObject SimObjectFromSuperquadric(const Superquadric& sq, const std::string& name, int grid_per_face = 10);
// A mesh (world frame) cut into `slabs` convex pieces across its longest axis `axis_world`.
SimObject SimObjectFromMeshSlabs(const TriangleMesh& mesh_world, const Vector3d& axis_world, int slabs,
                                 const std::string& name);
// The truth file of `sq-eval scene`: a superquadric, or a mesh with `collision_vhacd.obj` beside it
// (its objects are the pieces) or else cut into slabs. Also returns the table plane. The mass: a
// catalogue object's by its name (CatalogueObjectMass), a mesh's from model.urdf beside it.
struct SimScene {
  SimObject object;
  Plane table;
};
Expected<SimScene> SimSceneFromTruthFile(const std::string& truth_path, int slabs = 4);
// The objects ("o" or "g" groups) of an OBJ file as separate meshes.
Expected<std::vector<TriangleMesh>> ReadObjGroups(const std::string& path);

struct GraspTrialOptions {
  // An object without a known mass (SimObject::mass_kg, density_kg_m3): MuJoCo's default geom density
  // (water; MuJoCo XML reference, geom/density).
  double density_kg_m3 = 1000.0;
  // Sliding friction of the hand's contacts: a rubber-like fingertip on cardboard or plastic, 0.5-0.8
  // (Engineering ToolBox, "Friction and Friction Coefficients", rubber on cardboard): the midpoint.
  double friction = 0.65;
  // Sliding friction of the object on the table (cardboard or plastic on a wooden table top): assumed,
  // not measured. The hand's geoms have priority 1, so its contacts take `friction` whatever this is.
  double table_friction = 0.5;
  double torsional_friction = 0.005;  // MuJoCo's default (XML reference, geom/friction)
  double rolling_friction = 0.0001;   // MuJoCo's default (XML reference, geom/friction)
  double solref_timeconst_s = 0.02;   // MuJoCo's default solref 0.02 1 (XML reference, geom/solref)
  double solref_damping = 1.0;
  // Hand contacts: twice the time step, the stiffest solref MuJoCo's XML reference advises. Not the
  // default 0.02: under it the 20 N parallel jaws sank 21 mm into a box and dropped it, with 0.004
  // 0.8 mm and a lift (tests/sim_trial_test.cpp, ParallelJawFromAboveLifts).
  double hand_solref_timeconst_s = 0.004;
  double timestep_s = 0.002;       // MuJoCo's default timestep (XML reference, option/timestep)
  // MuJoCo's noslip solver against the creep of its soft friction (XML reference,
  // option/noslip_iterations). Not 0 (MuJoCo's default): the three box grasps of
  // tests/sim_trial_test.cpp slipped 3.7, 3.6 and 8.0 mm, with 5 iterations 0.8, 0.9 and 5.4 mm.
  int noslip_iterations = 5;
  double impratio = 10.0;          // elliptic cones with impratio 10 against slip (MuJoCo docs, Modeling: "Preventing slip")
  double approach_time_s = 0.5;
  double settle_time_s = 0.3;      // after closing, before lifting
  double lift_height_m = 0.10;
  double lift_time_s = 1.0;
  double hold_time_s = 2.0;
  double max_slip_m = 0.01;        // success: the object moves at most this relative to the hand
  double penetration_tolerance_m = 0.001;  // a start contact deeper than this is a penetration
  bool record_frames = false;      // fill GraspTrialResult::frames
};

// A picture's worth of a trial (sq-eval simulate --frames): the object's piece vertices and the
// hand's solids (palm and jaws as box-like superquadrics, phalanges as rounded ones), world frame.
struct TrialFrame {
  std::string name;  // "before_closing" (at the grasp pose), "closed", "lifted" (end of the hold)
  std::vector<Vector3d> object_points;
  std::vector<Superquadric> hand_parts;
};

struct GraspTrialResult {
  bool success = false;
  std::string outcome;            // "lifted", "start_penetrates_object", "start_penetrates_table", "not_lifted", "slipped"
  double lift_m = 0.0;            // the object's rise along the table normal, rest to end of hold
  double slip_m = 0.0;            // |change of the object's position in the hand frame|, start of lift to end of hold
  int contacts = 0;               // hand-object contacts at the end of the hold
  int contacts_closed = 0;        // hand-object contacts when the digits have closed
  double start_penetration_m = 0.0;  // deepest hand-object or hand-table contact at the start pose
  double max_penetration_m = 0.0;    // deepest hand-object contact during the trial
  double object_mass_kg = 0.0;
  int steps = 0;
  double sim_time_s = 0.0;
  double time_ms = 0.0;           // CPU time of building and running the model
  std::vector<TrialFrame> frames;  // with GraspTrialOptions::record_frames
  nlohmann::json ToJson() const;
};

// One trial. InvalidInput when the model cannot be built (a degenerate piece, say).
Expected<GraspTrialResult> RunGraspTrial(const SimScene& scene, const HandModel& hand, const Isometry3d& root_from_pregrasp,
                                         const Isometry3d& root_from_grasp, const GraspTrialOptions& options = {});

// The MJCF document of a trial (for inspection; RunGraspTrial loads the same text).
std::string GraspTrialMjcf(const SimScene& scene, const HandModel& hand, const Isometry3d& root_from_pregrasp,
                           const GraspTrialOptions& options);

}  // namespace sq
