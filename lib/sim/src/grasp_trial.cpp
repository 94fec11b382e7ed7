// The grasp-and-lift trial in MuJoCo (grasp_trial.h, docs/method.md "Simulated grasp and lift").
#include "sq/sim/grasp_trial.h"

#include <csetjmp>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <memory>
#include <sstream>

#include <Eigen/Geometry>
#include <mujoco/mujoco.h>

namespace sq {
namespace {

std::string F(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}
std::string V(const Vector3d& v) { return F(v.x()) + " " + F(v.y()) + " " + F(v.z()); }
std::string Q(const Matrix3d& r) {
  const Eigen::Quaterniond q(r);
  return F(q.w()) + " " + F(q.x()) + " " + F(q.y()) + " " + F(q.z());
}

// Collision classes: the hand (2) touches the object and the table (1), not itself.
// Hand contacts take the hand's solref (solmix 1000 makes the pair's mix the hand's).
const char* kHandGeom = "contype=\"2\" conaffinity=\"1\" class=\"hand\"";
const char* kWorldGeom = "contype=\"1\" conaffinity=\"3\"";

// The digits' drives have inertia (armature: 0.001 kg m^2 per hinge, 0.1 kg per slide). Not 0.0001
// per hinge: the planner's left-hand grasp of the test box slipped 10.8 mm, with 0.001 5.4 mm
// (tests/sim_trial_test.cpp, PlannedGraspsOfBothHandsLift).
void AppendHingeDigit(const DigitModel& d, const Matrix3d& hp, std::size_t index, std::ostringstream& x,
                      std::ostringstream& actuators) {
  const Vector3d axis = hp * d.direction.cross(Vector3d::UnitZ()).normalized();
  const double lo = std::min(d.open, d.closed), hi = std::max(d.open, d.closed);
  // Stiff enough that the limit, not the gain, sets the squeeze once the digit touches.
  const double kp = 10.0 * d.effort / std::abs(d.closed - d.open);
  Vector3d pos = hp * d.base;
  for (std::size_t k = 0; k < d.phalanges_m.size(); ++k) {
    const std::string name = d.name + "_" + std::to_string(k);
    x << "<body name=\"" << name << "\" pos=\"" << V(pos) << "\">"
      << "<joint name=\"" << name << "\" type=\"hinge\" axis=\"" << V(axis) << "\" range=\"" << F(lo) << " " << F(hi)
      << "\" limited=\"true\" damping=\"0.002\" armature=\"0.001\"/>"
      << "<geom name=\"" << name << "\" type=\"capsule\" fromto=\"0 0 0 " << V(hp * d.direction * d.phalanges_m[k])
      << "\" size=\"" << F(d.radius_m) << "\" " << kHandGeom << "/>";
    actuators << "<position name=\"" << name << "\" joint=\"" << name << "\" kp=\"" << F(kp)
              << "\" forcelimited=\"true\" forcerange=\"" << F(-d.effort) << " " << F(d.effort) << "\"/>";
    pos = hp * d.direction * d.phalanges_m[k];
  }
  for (std::size_t k = 0; k < d.phalanges_m.size(); ++k) x << "</body>";
  (void)index;
}

void AppendSlideDigit(const DigitModel& d, const Matrix3d& hp, std::ostringstream& x, std::ostringstream& actuators) {
  const double lo = std::min(d.open, d.closed), hi = std::max(d.open, d.closed);
  const double kp = 10.0 * d.effort / std::abs(d.closed - d.open);
  Matrix3d box;  // the jaw's axes: closing direction, length, width
  box.col(0) = d.slide_axis;
  box.col(1) = d.direction;
  box.col(2) = d.slide_axis.cross(d.direction).normalized();
  box.col(1) = box.col(2).cross(box.col(0));
  const double length = d.phalanges_m.front();
  x << "<body name=\"" << d.name << "\" pos=\"" << V(hp * d.base) << "\">"
    << "<joint name=\"" << d.name << "\" type=\"slide\" axis=\"" << V(hp * d.slide_axis) << "\" range=\"" << F(lo) << " "
    << F(hi) << "\" limited=\"true\" damping=\"1\" armature=\"0.1\"/>"
    << "<geom name=\"" << d.name << "\" type=\"box\" pos=\"" << V(hp * d.direction * (length / 2)) << "\" quat=\""
    << Q(hp * box) << "\" size=\"" << F(d.radius_m) << " " << F(length / 2) << " " << F(d.half_width_m) << "\" "
    << kHandGeom << "/></body>";
  actuators << "<position name=\"" << d.name << "\" joint=\"" << d.name << "\" kp=\"" << F(kp)
            << "\" forcelimited=\"true\" forcerange=\"" << F(-d.effort) << " " << F(d.effort) << "\"/>";
}

Vector3d ObjectOrigin(const SimObject& o) {
  Vector3d sum = Vector3d::Zero();
  std::size_t n = 0;
  for (const auto& p : o.pieces)
    for (const auto& v : p.vertices) sum += v, ++n;
  return n ? Vector3d(sum / double(n)) : Vector3d::Zero();
}

// Geom indices by role, filled after loading.
struct Roles {
  int object_body = -1, hand_body = -1, table_geom = -1, target_mocap = -1;
};

// Deepest penetrations of hand contacts with the object and with the table (>= 0), and the number
// of hand-object contacts.
struct ContactSummary {
  double object_depth = 0.0, table_depth = 0.0;
  int object_contacts = 0;
};
ContactSummary SummariseContacts(const mjModel* m, const mjData* d, const Roles& r) {
  ContactSummary s;
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    const int b1 = m->body_rootid[m->geom_bodyid[c.geom1]], b2 = m->body_rootid[m->geom_bodyid[c.geom2]];
    const bool hand = b1 == r.hand_body || b2 == r.hand_body;
    if (!hand) continue;
    const int other_geom = b1 == r.hand_body ? c.geom2 : c.geom1;
    const int other = b1 == r.hand_body ? b2 : b1;
    if (other == r.object_body) {
      ++s.object_contacts;
      s.object_depth = std::max(s.object_depth, -c.dist);
    } else if (other_geom == r.table_geom) {
      s.table_depth = std::max(s.table_depth, -c.dist);
    }
  }
  return s;
}

thread_local std::jmp_buf* g_mujoco_error_jump = nullptr;
thread_local char g_mujoco_error[512];
void OnMujocoError(const char* message) {
  std::snprintf(g_mujoco_error, sizeof g_mujoco_error, "%s", message);
  if (g_mujoco_error_jump) std::longjmp(*g_mujoco_error_jump, 1);
}
void OnMujocoWarning(const char*) {}  // counted in mjData::warning instead

double CpuMs() { return 1000.0 * double(std::clock()) / CLOCKS_PER_SEC; }

}  // namespace

nlohmann::json GraspTrialResult::ToJson() const {
  return {{"success", success},
          {"outcome", outcome},
          {"lift_m", lift_m},
          {"slip_m", slip_m},
          {"contacts", contacts},
          {"contacts_closed", contacts_closed},
          {"start_penetration_m", start_penetration_m},
          {"max_penetration_m", max_penetration_m},
          {"object_mass_kg", object_mass_kg},
          {"steps", steps},
          {"sim_time_s", sim_time_s},
          {"time_ms", time_ms}};
}

std::string GraspTrialMjcf(const SimScene& scene, const HandModel& hand, const Isometry3d& root_from_pregrasp,
                           const GraspTrialOptions& o) {
  std::ostringstream x, actuators;
  x << "<mujoco model=\"sq-sim\"><compiler angle=\"radian\" boundmass=\"0.0001\" boundinertia=\"1e-9\"/>"
    << "<option timestep=\"" << F(o.timestep_s) << "\" cone=\"elliptic\" impratio=\"" << F(o.impratio) << "\" noslip_iterations=\"" << o.noslip_iterations << "\"/>"
    << "<size njmax=\"2000\" nconmax=\"500\"/>"
    << "<default><geom friction=\"" << F(o.friction) << " " << F(o.torsional_friction) << " " << F(o.rolling_friction)
    << "\" solref=\"" << F(o.solref_timeconst_s) << " " << F(o.solref_damping) << "\" condim=\"4\"/>"
    << "<default class=\"hand\"><geom solref=\"" << F(o.hand_solref_timeconst_s) << " 1\" solmix=\"1000\"/></default>"
    << "</default><asset>";
  const Vector3d origin = ObjectOrigin(scene.object);
  for (std::size_t i = 0; i < scene.object.pieces.size(); ++i) {
    x << "<mesh name=\"piece" << i << "\" vertex=\"";
    for (const auto& v : scene.object.pieces[i].vertices) x << V(v - origin) << " ";
    x << "\"/>";
  }
  x << "</asset><worldbody>";
  // The table: a plane through the scene's support plane, normal up.
  x << "<geom name=\"table\" type=\"plane\" size=\"2 2 0.1\" pos=\"" << V(-scene.table.offset * scene.table.normal)
    << "\" zaxis=\"" << V(scene.table.normal) << "\" " << kWorldGeom << "/>";
  x << "<body name=\"object\" pos=\"" << V(origin) << "\"><freejoint name=\"object\"/>";
  for (std::size_t i = 0; i < scene.object.pieces.size(); ++i)
    x << "<geom name=\"piece" << i << "\" type=\"mesh\" mesh=\"piece" << i << "\" density=\"" << F(o.density_kg_m3) << "\" "
      << kWorldGeom << "/>";
  x << "</body>";
  const std::string pose = "pos=\"" + V(root_from_pregrasp.translation()) + "\" quat=\"" + Q(root_from_pregrasp.linear()) + "\"";
  x << "<body name=\"target\" mocap=\"true\" " << pose << "/>";
  const Matrix3d& hp = hand.hand_from_palm;
  const Vector3d s = hand.palm_half_size_m;
  const double m = hand.mass_kg;
  x << "<body name=\"hand\" " << pose << "><freejoint name=\"hand\"/><inertial pos=\"" << V(hp * hand.palm_center_m)
    << "\" mass=\"" << F(m) << "\" fullinertia=\"";
  // The palm box's inertia in the hand frame.
  const Matrix3d ip = Vector3d(m / 3 * (s.y() * s.y() + s.z() * s.z()), m / 3 * (s.x() * s.x() + s.z() * s.z()),
                               m / 3 * (s.x() * s.x() + s.y() * s.y())).asDiagonal();
  const Matrix3d ih = hp * ip * hp.transpose();
  x << F(ih(0, 0)) << " " << F(ih(1, 1)) << " " << F(ih(2, 2)) << " " << F(ih(0, 1)) << " " << F(ih(0, 2)) << " " << F(ih(1, 2))
    << "\"/><geom name=\"palm\" type=\"box\" size=\"" << V(s) << "\" pos=\"" << V(hp * hand.palm_center_m) << "\" quat=\""
    << Q(hp) << "\" " << kHandGeom << "/>";
  for (std::size_t i = 0; i < hand.digits.size(); ++i) {
    if (hand.digits[i].slide) AppendSlideDigit(hand.digits[i], hp, x, actuators);
    else AppendHingeDigit(hand.digits[i], hp, i, x, actuators);
  }
  x << "</body></worldbody><equality><weld body1=\"hand\" body2=\"target\" solref=\"0.005 1\"/></equality><actuator>"
    << actuators.str() << "</actuator></mujoco>";
  return x.str();
}

namespace {

// The loaded model and its data, freed together.
struct Sim {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  ~Sim() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
};

Status LoadModel(const std::string& xml, Sim* sim) {
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* name = "sq_sim_trial.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(xml.size())) != 0)
    return Internal("MuJoCo: cannot make the in-memory model file");
  const int i = mj_findFileVFS(vfs.get(), name);
  std::memcpy(vfs->filedata[i], xml.data(), xml.size());
  char error[1000] = "";
  sim->m = mj_loadXML(name, vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (!sim->m) return InvalidInput(std::string("MuJoCo cannot build the trial's model: ") + error);
  sim->d = mj_makeData(sim->m);
  return Status::Ok();
}

Isometry3d BodyPose(const mjData* d, int body) {
  Isometry3d t = Isometry3d::Identity();
  t.translation() = Vector3d(d->xpos[3 * body], d->xpos[3 * body + 1], d->xpos[3 * body + 2]);
  Matrix3d r;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) r(a, b) = d->xmat[9 * body + 3 * a + b];
  t.linear() = r;
  return t;
}

// Holds every hand body up against gravity (the arm carries the hand; the weld only places it).
void CompensateHandGravity(const mjModel* m, mjData* d, int hand_body) {
  for (int b = 0; b < m->nbody; ++b) {
    if (m->body_rootid[b] != hand_body) continue;
    for (int k = 0; k < 3; ++k) d->xfrc_applied[6 * b + k] = -m->body_mass[b] * m->opt.gravity[k];
  }
}

void SetTarget(mjData* d, int mocap, const Vector3d& p, const Eigen::Quaterniond& q) {
  for (int k = 0; k < 3; ++k) d->mocap_pos[3 * mocap + k] = p[k];
  d->mocap_quat[4 * mocap] = q.w();
  d->mocap_quat[4 * mocap + 1] = q.x();
  d->mocap_quat[4 * mocap + 2] = q.y();
  d->mocap_quat[4 * mocap + 3] = q.z();
}

// The object's vertices and the hand's solids as they are now.
TrialFrame Snapshot(const char* name, const mjModel* m, const mjData* d, const Roles& r, const SimObject& object,
                    const Vector3d& origin) {
  TrialFrame f;
  f.name = name;
  const Isometry3d world_from_object = BodyPose(d, r.object_body);
  for (const auto& p : object.pieces)
    for (const auto& v : p.vertices) f.object_points.push_back(world_from_object * (v - origin));
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->body_rootid[m->geom_bodyid[g]] != r.hand_body) continue;
    Superquadric s;
    const mjtNum* size = m->geom_size + 3 * g;
    if (m->geom_type[g] == mjGEOM_BOX) {
      s.size = Vector3d(size[0], size[1], size[2]);
      s.epsilon = Eigen::Vector2d(0.1, 0.1);
    } else if (m->geom_type[g] == mjGEOM_CAPSULE) {
      s.size = Vector3d(size[0], size[0], size[1] + size[0]);
      s.epsilon = Eigen::Vector2d(0.6, 1.0);
    } else {
      continue;
    }
    s.center = Vector3d(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) s.rotation(a, b) = d->geom_xmat[9 * g + 3 * a + b];
    f.hand_parts.push_back(s);
  }
  return f;
}

double Smooth(double s) { return s <= 0 ? 0.0 : s >= 1 ? 1.0 : 0.5 - 0.5 * std::cos(3.14159265358979323846 * s); }

}  // namespace

namespace {

// The trial itself; RunGraspTrial catches MuJoCo's fatal errors around it.
Expected<GraspTrialResult> RunTrial(const SimScene& scene, const HandModel& hand, const Isometry3d& root_from_pregrasp,
                                    const Isometry3d& root_from_grasp, const GraspTrialOptions& o) {
  const double cpu0 = CpuMs();
  Sim sim;
  SQ_RETURN_IF_ERROR(LoadModel(GraspTrialMjcf(scene, hand, root_from_pregrasp, o), &sim));
  mjModel* m = sim.m;
  mjData* d = sim.d;
  Roles r;
  r.object_body = mj_name2id(m, mjOBJ_BODY, "object");
  r.hand_body = mj_name2id(m, mjOBJ_BODY, "hand");
  r.table_geom = mj_name2id(m, mjOBJ_GEOM, "table");
  r.target_mocap = m->body_mocapid[mj_name2id(m, mjOBJ_BODY, "target")];
  GraspTrialResult res;
  res.object_mass_kg = m->body_subtreemass[r.object_body];
  // Open digits: each actuator's target is its digit's open end of the range.
  {
    int a = 0;
    for (const auto& dg : hand.digits)
      for (std::size_t k = 0; k < (dg.slide ? 1 : dg.phalanges_m.size()); ++k, ++a) {
        d->ctrl[a] = dg.open;
        d->qpos[m->jnt_qposadr[m->actuator_trnid[2 * a]]] = dg.open;
      }
  }
  mj_forward(m, d);
  const ContactSummary start = SummariseContacts(m, d, r);
  res.start_penetration_m = std::max(start.object_depth, start.table_depth);
  res.time_ms = CpuMs() - cpu0;
  if (start.object_depth > o.penetration_tolerance_m || start.table_depth > o.penetration_tolerance_m) {
    res.outcome = start.object_depth >= start.table_depth ? "start_penetrates_object" : "start_penetrates_table";
    res.max_penetration_m = start.object_depth;
    return res;
  }
  const double t_settle = 0.1, t_approach = t_settle + o.approach_time_s, t_closed = t_approach + hand.closing_time_s;
  const double t_lift = t_closed + o.settle_time_s, t_lifted = t_lift + o.lift_time_s, t_end = t_lifted + o.hold_time_s;
  const Eigen::Quaterniond q_pre(root_from_pregrasp.linear()), q_grasp(root_from_grasp.linear());
  const Vector3d up = scene.table.normal;
  const Vector3d origin = ObjectOrigin(scene.object);
  Vector3d object_rest = Vector3d::Zero(), object_in_hand_lift = Vector3d::Zero();
  bool rest_taken = false, lift_taken = false;
  const int steps = static_cast<int>(std::ceil(t_end / o.timestep_s));
  for (int step = 0; step < steps; ++step) {
    const double t = d->time;
    if (t < t_settle) {
      SetTarget(d, r.target_mocap, root_from_pregrasp.translation(), q_pre);
    } else if (t < t_approach) {
      if (!rest_taken) object_rest = BodyPose(d, r.object_body).translation(), rest_taken = true;
      const double s = Smooth((t - t_settle) / o.approach_time_s);
      SetTarget(d, r.target_mocap, (1 - s) * root_from_pregrasp.translation() + s * root_from_grasp.translation(),
                q_pre.slerp(s, q_grasp));
    } else if (t < t_lift) {
      SetTarget(d, r.target_mocap, root_from_grasp.translation(), q_grasp);
      const double s = std::min(1.0, (t - t_approach) / hand.closing_time_s);
      int a = 0;
      for (const auto& dg : hand.digits)
        for (std::size_t k = 0; k < (dg.slide ? 1 : dg.phalanges_m.size()); ++k, ++a)
          d->ctrl[a] = dg.open + s * (dg.closed - dg.open);
      if (t >= t_closed && res.contacts_closed == 0) res.contacts_closed = SummariseContacts(m, d, r).object_contacts;
    } else {
      if (!lift_taken) {
        object_in_hand_lift = BodyPose(d, r.hand_body).inverse() * BodyPose(d, r.object_body).translation();
        lift_taken = true;
      }
      const double s = Smooth((t - t_lift) / o.lift_time_s);
      SetTarget(d, r.target_mocap, root_from_grasp.translation() + s * o.lift_height_m * up, q_grasp);
    }
    if (o.record_frames) {
      const double dt = o.timestep_s;
      if (t < t_approach && t + dt >= t_approach) res.frames.push_back(Snapshot("before_closing", m, d, r, scene.object, origin));
      if (t < t_lift && t + dt >= t_lift) res.frames.push_back(Snapshot("closed", m, d, r, scene.object, origin));
    }
    CompensateHandGravity(m, d, r.hand_body);
    mj_step(m, d);
    res.max_penetration_m = std::max(res.max_penetration_m, SummariseContacts(m, d, r).object_depth);
  }
  res.steps = steps;
  res.sim_time_s = d->time;
  const Vector3d object_end = BodyPose(d, r.object_body).translation();
  res.lift_m = up.dot(object_end - object_rest);
  res.slip_m = (BodyPose(d, r.hand_body).inverse() * object_end - object_in_hand_lift).norm();
  res.contacts = SummariseContacts(m, d, r).object_contacts;
  if (o.record_frames) res.frames.push_back(Snapshot("lifted", m, d, r, scene.object, origin));
  const bool unstable = d->warning[mjWARN_BADQACC].number > 0 || !std::isfinite(res.lift_m + res.slip_m);
  if (unstable) res.outcome = "unstable";
  else if (res.lift_m < o.lift_height_m - o.max_slip_m) res.outcome = "not_lifted";
  else if (res.slip_m > o.max_slip_m) res.outcome = "slipped";
  else res.outcome = "lifted";
  res.success = res.outcome == "lifted";
  res.time_ms = CpuMs() - cpu0;
  return res;
}

}  // namespace

Expected<GraspTrialResult> RunGraspTrial(const SimScene& scene, const HandModel& hand, const Isometry3d& root_from_pregrasp,
                                         const Isometry3d& root_from_grasp, const GraspTrialOptions& o) {
  if (scene.object.pieces.empty()) return InvalidInput(scene.object.name + ": no convex piece to simulate");
  if (hand.digits.empty()) return InvalidInput(hand.robot + ": hand " + hand.hand + " has no digits");
  // MuJoCo's default error handler exits the process: a fatal error returns here instead (the
  // trial's model and data are then not freed).
  struct Handlers {
    void (*error)(const char*) = mju_user_error;
    void (*warning)(const char*) = mju_user_warning;
    ~Handlers() {
      mju_user_error = error;
      mju_user_warning = warning;
      g_mujoco_error_jump = nullptr;
    }
  } previous;
  std::jmp_buf jump;
  mju_user_error = OnMujocoError;
  mju_user_warning = OnMujocoWarning;
  g_mujoco_error_jump = &jump;
  if (setjmp(jump) != 0) return Internal(std::string("MuJoCo: ") + g_mujoco_error);
  return RunTrial(scene, hand, root_from_pregrasp, root_from_grasp, o);
}

}  // namespace sq
