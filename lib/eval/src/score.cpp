#include "sq/eval/score.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include "sq/core/random_draws.h"
#include "sq/metrics/metrics.h"
#include "sq/io/json_io.h"
#include "score_internal.h"

namespace sq {
namespace {

void Bounds(const std::vector<Vector3d>& points, Vector3d* lo, Vector3d* hi) {
  *lo = Vector3d::Constant(1e300);
  *hi = Vector3d::Constant(-1e300);
  for (const auto& p : points) {
    *lo = lo->cwiseMin(p);
    *hi = hi->cwiseMax(p);
  }
}

}  // namespace

Status ValidateFitScoreOptions(const FitScoreOptions& o) {
  if (o.chamfer_query_samples < 1 || o.chamfer_reference_samples < 1 || o.iou_samples < 1)
    return InvalidArgument("sample counts must be >= 1");
  return Status::Ok();
}

double MonteCarloIou(const std::function<bool(const Vector3d&)>& inside_a,
                     const std::function<bool(const Vector3d&)>& inside_b, const Vector3d& lo, const Vector3d& hi,
                     std::size_t samples, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::size_t both = 0, either = 0;
  for (std::size_t i = 0; i < samples; ++i) {
    const Vector3d p = lo + internal::UniformVector(rng).cwiseProduct(hi - lo);
    const bool a = inside_a(p), b = inside_b(p);
    both += a && b;
    either += a || b;
  }
  return either == 0 ? 0.0 : static_cast<double>(both) / either;
}

FitScore ScoreFit(const TrueShape& truth, const Superquadric& fit, const FitScoreOptions& o,
                  const std::vector<Vector3d>* truth_samples) {
  FitScore s;
  // Chamfer of the full closed surfaces: the occluded side counts as much as the visible one.
  // Each surface is sampled once; the first query_samples of its (independent, uniform) samples
  // are its query set, and all of them its reference set against the other surface.
  const std::size_t n = std::max(o.chamfer_query_samples, o.chamfer_reference_samples);
  std::vector<Vector3d> drawn;
  if (truth_samples == nullptr || truth_samples->size() < n) drawn = truth.SampleSurface(n, o.seed);
  const std::vector<Vector3d>& truth_ref = drawn.empty() ? *truth_samples : drawn;
  const auto fit_ref = SampleSurfaceUniform(fit, n, o.seed + 1);
  const std::vector<Vector3d> truth_query(truth_ref.begin(), truth_ref.begin() + o.chamfer_query_samples);
  const std::vector<Vector3d> truth_reference(truth_ref.begin(), truth_ref.begin() + n);
  const std::vector<Vector3d> fit_query(fit_ref.begin(), fit_ref.begin() + o.chamfer_query_samples);
  s.chamfer_truth_to_fit_m = score_internal::Mean(NearestNeighbourDistances(fit_ref, truth_query));
  s.chamfer_fit_to_truth_m = score_internal::Mean(NearestNeighbourDistances(truth_reference, fit_query));
  s.chamfer_m = 0.5 * (s.chamfer_truth_to_fit_m + s.chamfer_fit_to_truth_m);

  // IoU over the union of the two bounding boxes (the fitted one from its surface samples, grown
  // by 2 % so that the solid between samples is inside).
  Vector3d flo, fhi;
  Bounds(fit_ref, &flo, &fhi);
  const Vector3d grow = 0.02 * (fhi - flo);
  const Vector3d lo = truth.lower().cwiseMin(flo - grow), hi = truth.upper().cwiseMax(fhi + grow);
  s.iou = MonteCarloIou([&](const Vector3d& p) { return truth.Contains(p); },
                        [&](const Vector3d& p) { return InsideOutside(fit, p) < 1.0; }, lo, hi, o.iou_samples,
                        o.seed + 4);

  // Canonical form: match the true axes to the fitted axes (6 permutations).
  const Matrix3d rt = truth.box_rotation(), rf = fit.rotation;
  std::array<int, 3> perm{0, 1, 2}, best_perm = perm;
  double best = -1.0;
  do {
    double sum = 0.0;
    for (int i = 0; i < 3; ++i) sum += std::abs(rt.col(i).dot(rf.col(perm[i])));
    if (sum > best) {
      best = sum;
      best_perm = perm;
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  s.size_true_m = truth.box_size();
  for (int i = 0; i < 3; ++i) s.size_fit_m[i] = fit.size[best_perm[i]];
  s.size_error_max_m = (s.size_fit_m - s.size_true_m).cwiseAbs().maxCoeff();
  s.center_error_m = (fit.center - truth.box_center()).norm();
  s.centroid_error_m = (fit.center - truth.Centroid()).norm();
  const Vector3d a = s.size_true_m;
  for (int i = 0; i < 3; ++i) {
    bool distinct = true;
    for (int j = 0; j < 3; ++j)
      if (j != i && std::abs(a[i] - a[j]) <= 0.1 * std::max(a[i], a[j])) distinct = false;
    if (!distinct) continue;
    const double c = std::min(1.0, std::abs(rt.col(i).dot(rf.col(best_perm[i]))));
    s.axis_error_rad = std::max(s.axis_error_rad, std::acos(c));
  }
  return s;
}

nlohmann::json FitScore::ToJson() const {
  return {{"chamfer_m", chamfer_m},
          {"chamfer_truth_to_fit_m", chamfer_truth_to_fit_m},
          {"chamfer_fit_to_truth_m", chamfer_fit_to_truth_m},
          {"iou", iou},
          {"size_true_m", ToJsonArray(size_true_m)},
          {"size_fit_m", ToJsonArray(size_fit_m)},
          {"size_error_max_m", size_error_max_m},
          {"center_error_m", center_error_m},
          {"centroid_error_m", centroid_error_m},
          {"axis_error_rad", axis_error_rad}};
}

GraspCandidateScore ScoreHand(const TrueShape& truth, const Plane& table, const HandPose& hand,
                              const GraspScoreOptions& o, const std::vector<Vector3d>* surface_samples) {
  GraspCandidateScore s;
  s.hand = hand.hand;
  s.feasible = hand.feasible;
  s.time_ms = hand.time_ms;
  auto add = [&s](std::string name, bool passed, double value, double limit, std::string reason) {
    s.checks.push_back({std::move(name), passed, value, limit, passed ? std::string() : std::move(reason)});
  };
  const Superquadric& h = hand.ellipsoid;
  const Vector3d normal = score_internal::PalmNormal(hand);

  // Table clearance of the palm-side half of the posed ellipsoid (the half whose points the grasp
  // cost samples, paper section III-B), and of the whole ellipsoid for the record.
  double half_min = std::numeric_limits<double>::infinity(), whole_min = half_min;
  if (h.epsilon == Eigen::Vector2d(1.0, 1.0)) {
    // Exact for an ellipsoid (the hand model's H, method.md section 4): its surface is c + R S u,
    // |u| = 1, where the height is h(c) + u.w with w = S R^T n (n the table normal), least at
    // u = -w / |w|. The palm-side half is u.v <= 0 with v = S R^T m (m the palm normal), a
    // hemisphere of u: a linear function's minimum over it is the global one when that lies in
    // it, else on the rim u.v = 0, where it is -|w'|, w' = w minus its component along v.
    const Matrix3d rs = h.rotation * h.size.asDiagonal();
    const Vector3d w = rs.transpose() * table.normal, v = rs.transpose() * normal;
    const double centre_height = table.SignedDistance(h.center);
    whole_min = centre_height - w.norm();
    const Vector3d v_unit = v.normalized();
    half_min = -w.dot(v) >= 0.0 ? centre_height - (w - w.dot(v_unit) * v_unit).norm() : whole_min;
  } else {
    for (const Vector3d& p : SampleSurfaceUniform(h, std::max<std::size_t>(o.ellipsoid_samples, 10), o.seed)) {
      const double height = table.SignedDistance(p);
      whole_min = std::min(whole_min, height);
      if ((p - h.center).dot(normal) <= 0.0) half_min = std::min(half_min, height);
    }
  }
  s.table_clearance_m = half_min;
  s.whole_ellipsoid_clearance_m = whole_min;
  add("table_clearance", half_min >= o.min_table_clearance_m, half_min, o.min_table_clearance_m,
      "palm-side half of the hand ellipsoid reaches " + std::to_string(-half_min * 1000.0) + " mm below the table");

  // Palm outside the true shape, and its distance to the surface.
  std::vector<Vector3d> drawn;
  if (surface_samples == nullptr) drawn = truth.SampleSurface(o.surface_samples, o.seed + 1);
  const std::vector<Vector3d>& surface = surface_samples ? *surface_samples : drawn;
  s.palm_inside = truth.Contains(hand.position);
  // One query: a scan is cheaper than building a k-d tree over the samples.
  double d2 = std::numeric_limits<double>::infinity();
  for (const Vector3d& p : surface) d2 = std::min(d2, (p - hand.position).squaredNorm());
  const double d = std::sqrt(d2);
  s.palm_surface_distance_m = s.palm_inside ? -d : d;
  add("palm_outside", !s.palm_inside, s.palm_surface_distance_m, 0.0,
      "palm is " + std::to_string(d * 1000.0) + " mm inside the object");

  // Hand centre against the true centroid, across the palm (perpendicular to the palm normal).
  const Vector3d delta = h.center - truth.Centroid();
  s.offset_along_normal_m = delta.dot(normal);
  s.offset_m = (delta - s.offset_along_normal_m * normal).norm();
  add("centred", s.offset_m <= o.max_offset_m, s.offset_m, o.max_offset_m,
      "hand centre is " + std::to_string(s.offset_m * 1000.0) + " mm off the centroid across the palm");

  // Width of the object along the closing direction against the hand's aperture (ClosingDirectionOf).
  const score_internal::ClosingDirection across = score_internal::ClosingDirectionOf(hand, normal, o.aperture_m);
  const std::optional<double> width = score_internal::WidthAlong(surface, across);
  s.width_m = width.value_or(std::numeric_limits<double>::infinity());
  add("width", s.width_m <= across.aperture_m, s.width_m, across.aperture_m,
      width ? score_internal::WidthReason("object", s.width_m, across)
            : std::string("no true surface lies within the grip box"));

  add("feasible", hand.feasible, hand.feasible ? 1.0 : 0.0, 1.0, "sq-grasp reports the candidate infeasible");

  // Reachability as reported by sq-grasp (its IK on the arm's chain).
  if (!hand.reachable && !hand.position_error_m && !hand.orientation_error_rad) {
    if (o.require_reachability) add("reachable", false, 0.0, 1.0, "reachability not reported");
  } else {
    bool ok = hand.reachable.value_or(true);
    std::string why = ok ? "" : "sq-grasp reports it unreachable";
    if (hand.position_error_m && *hand.position_error_m > o.max_position_error_m) {
      ok = false;
      why = "IK position error " + std::to_string(*hand.position_error_m * 1000.0) + " mm";
    }
    if (hand.orientation_error_rad && *hand.orientation_error_rad > o.max_orientation_error_rad) {
      ok = false;
      why = "IK orientation error " + std::to_string(*hand.orientation_error_rad) + " rad";
    }
    add("reachable", ok, hand.position_error_m.value_or(ok ? 0.0 : 1.0), o.max_position_error_m, why);
  }
  s.passed = std::all_of(s.checks.begin(), s.checks.end(), [](const ScoreCheck& c) { return c.passed; });
  return s;
}

nlohmann::json GraspCandidateScore::ToJson() const {
  nlohmann::json checks_json = nlohmann::json::object(), reasons = nlohmann::json::array();
  for (const auto& c : checks) {
    checks_json[c.name] = {{"passed", c.passed}, {"value", c.value}, {"limit", c.limit}};
    if (!c.passed) reasons.push_back(c.name + ": " + c.reason);
  }
  nlohmann::json j = {{"hand", hand},
                       {"feasible", feasible},
                       {"time_ms", time_ms},
                       {"passed", passed},
                       {"reasons", reasons},
                       {"checks", checks_json},
                       {"table_clearance_m", table_clearance_m},
                       {"whole_ellipsoid_clearance_m", whole_ellipsoid_clearance_m},
                       {"palm_inside", palm_inside},
                       {"palm_surface_distance_m", palm_surface_distance_m},
                       {"offset_m", offset_m},
                       {"offset_along_normal_m", offset_along_normal_m},
                       {"width_m", width_m}};
  if (part >= 0) {
    j["part"] = part;
    j["part_region_samples"] = part_region_samples;
  }
  return j;
}

nlohmann::json GraspScore::ToJson() const {
  nlohmann::json c = nlohmann::json::array();
  for (const auto& k : candidates) c.push_back(k.ToJson());
  return {{"best", best}, {"passed", passed}, {"candidates", c},
          {"note", "geometric proxy checks against the true shape, not a robot success rate"}};
}

namespace {

std::optional<double> FindNumber(const nlohmann::json& j, const std::vector<std::string>& keys) {
  for (const auto& k : keys)
    if (j.contains(k) && j[k].is_number()) return j[k].get<double>();
  return std::nullopt;
}

}  // namespace

Expected<HandPose> HandPoseFromJson(const nlohmann::json& c, const std::string& context) {
  HandPose h;
  if (!c.is_object()) return InvalidInput(context + ": expected an object");
  h.hand = c.value("hand", std::string("?"));
  auto position = JsonNumbers(c, "position", 3, context);
  if (!position.ok()) return position.status();
  h.position = *position;
  auto rotation = JsonMatrix3(c, "rotation", context);
  if (!rotation.ok()) return rotation.status();
  if (!IsRotation(*rotation, 1e-4)) return InvalidInput(context + ".rotation: not a rotation matrix");
  h.rotation = NearestRotation(*rotation);
  if (!c.contains("hand_ellipsoid")) return InvalidInput(context + ".hand_ellipsoid: missing");
  const auto& e = c["hand_ellipsoid"];
  const std::string ectx = context + ".hand_ellipsoid";
  auto size = JsonNumbers(e, "size", 3, ectx);
  if (!size.ok()) return size.status();
  auto center = JsonNumbers(e, "center", 3, ectx);
  if (!center.ok()) return center.status();
  auto erot = JsonMatrix3(e, "rotation", ectx);
  if (!erot.ok()) return erot.status();
  h.ellipsoid.size = *size;
  h.ellipsoid.center = *center;
  h.ellipsoid.rotation = NearestRotation(*erot);
  h.ellipsoid.epsilon = Eigen::Vector2d(1.0, 1.0);
  if (e.contains("epsilon")) {
    auto eps = JsonNumbers(e, "epsilon", 2, ectx);
    if (!eps.ok()) return eps.status();
    h.ellipsoid.epsilon = *eps;
  }
  SQ_RETURN_IF_ERROR(ValidateSuperquadric(h.ellipsoid).WithContext(ectx));
  if (c.contains("feasible") && c["feasible"].is_boolean()) h.feasible = c["feasible"];
  h.time_ms = FindNumber(c, {"time_ms"}).value_or(0.0);
  // Reachability: accepted at the candidate's top level or inside a "reachability"/"ik" block.
  for (const nlohmann::json* block : {&c, c.contains("reachability") ? &c["reachability"] : nullptr,
                                      c.contains("ik") ? &c["ik"] : nullptr}) {
    if (block == nullptr || !block->is_object()) continue;
    if (block->contains("reachable") && (*block)["reachable"].is_boolean()) h.reachable = (*block)["reachable"].get<bool>();
    if (auto v = FindNumber(*block, {"position_error_m", "ik_position_error_m"})) h.position_error_m = v;
    if (auto v = FindNumber(*block, {"orientation_error_rad", "ik_orientation_error_rad"})) h.orientation_error_rad = v;
  }
  if (c.contains("closing_axis") && c.contains("max_aperture_m") && c["max_aperture_m"].is_number()) {
    auto axis = JsonNumbers(c, "closing_axis", 3, context);
    if (!axis.ok()) return axis.status();
    if (!(axis->norm() > 1e-9)) return InvalidInput(context + ".closing_axis: zero vector");
    h.closing_axis = Vector3d(*axis);
    h.max_aperture_m = c["max_aperture_m"].get<double>();
    if (!(*h.max_aperture_m > 0.0)) return InvalidInput(context + ".max_aperture_m: expected > 0");
  }
  if (c.contains("grip_box")) {
    const std::string gctx = context + ".grip_box";
    const nlohmann::json& g = c["grip_box"];
    if (!g.is_object()) return InvalidInput(gctx + ": expected an object");
    auto center = JsonNumbers(g, "center", 3, gctx);
    if (!center.ok()) return center.status();
    auto rotation = JsonMatrix3(g, "rotation", gctx);
    if (!rotation.ok()) return rotation.status();
    if (!IsRotation(*rotation, 1e-4)) return InvalidInput(gctx + ".rotation: not a rotation matrix");
    auto half = JsonNumbers(g, "half_size", 3, gctx);
    if (!half.ok()) return half.status();
    if (!(half->minCoeff() > 0.0)) return InvalidInput(gctx + ".half_size: expected three values > 0");
    h.grip_box = GripBox{*center, NearestRotation(*rotation), *half};
  }
  return h;
}

bool GripBox::InCrossSection(const Vector3d& p) const {
  const Vector3d q = rotation.transpose() * (p - center);
  return std::abs(q.y()) <= half_size.y() && std::abs(q.z()) <= half_size.z();
}

namespace score_internal {

Vector3d PalmNormal(const HandPose& hand) {
  const Vector3d normal = hand.ellipsoid.center - hand.position;
  return normal.norm() > 1e-6 ? Vector3d(normal.normalized()) : Vector3d(hand.rotation.col(2));
}

ClosingDirection ClosingDirectionOf(const HandPose& hand, const Vector3d& palm_normal, double aperture_m) {
  ClosingDirection c;
  c.closing = hand.closing_axis && hand.max_aperture_m;
  c.axis = c.closing ? Vector3d(hand.closing_axis->normalized()) : palm_normal;
  c.aperture_m = c.closing ? *hand.max_aperture_m : aperture_m;
  c.grip = c.closing && hand.grip_box ? &*hand.grip_box : nullptr;
  return c;
}

std::optional<double> WidthAlong(const std::vector<Vector3d>& surface, const ClosingDirection& c,
                                 const std::function<bool(std::size_t)>& keep) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t j = 0; j < surface.size(); ++j) {
    if (keep && !keep(j)) continue;
    if (c.grip != nullptr && !c.grip->InCrossSection(surface[j])) continue;
    lo = std::min(lo, c.axis.dot(surface[j]));
    hi = std::max(hi, c.axis.dot(surface[j]));
  }
  if (!(hi >= lo)) return std::nullopt;
  return hi - lo;
}

std::string WidthReason(const std::string& subject, double width_m, const ClosingDirection& c) {
  return subject + " is " + std::to_string(width_m * 1000.0) + " mm wide along the " +
         (c.closing ? c.grip ? "closing axis within the grip box, span " : "closing axis, span "
                    : "palm normal, aperture ") +
         std::to_string(c.aperture_m * 1000.0) + " mm";
}

}  // namespace score_internal

namespace {
Expected<GraspScore> ScoreGraspDocumentUnchecked(const TrueShape& truth, const Plane& table, const nlohmann::json& doc,
                                                 const GraspScoreOptions& o, const std::string& context,
                                                 const std::vector<Vector3d>* surface_samples);
}  // namespace

Expected<GraspScore> ScoreGraspDocument(const TrueShape& truth, const Plane& table, const nlohmann::json& doc,
                                        const GraspScoreOptions& o, const std::string& context,
                                        const std::vector<Vector3d>* surface_samples) {
  // A field of the wrong type is bad input, not a crash.
  try {
    return ScoreGraspDocumentUnchecked(truth, table, doc, o, context, surface_samples);
  } catch (const nlohmann::json::exception& e) {
    return InvalidInput(context + ": " + e.what());
  }
}

namespace {
Expected<GraspScore> ScoreGraspDocumentUnchecked(const TrueShape& truth, const Plane& table, const nlohmann::json& doc,
                                                 const GraspScoreOptions& o, const std::string& context,
                                                 const std::vector<Vector3d>* surface_samples) {
  if (!doc.is_object() || !doc.contains("grasps") || !doc["grasps"].is_array())
    return InvalidInput(context + ".grasps: expected a list of candidates");
  GraspScore s;
  s.best = doc.contains("best") && doc["best"].is_number_integer() ? doc["best"].get<int>() : -1;
  std::vector<Vector3d> drawn;
  if (surface_samples == nullptr) drawn = truth.SampleSurface(o.surface_samples, o.seed + 1);
  const std::vector<Vector3d>& surface = surface_samples ? *surface_samples : drawn;
  for (std::size_t i = 0; i < doc["grasps"].size(); ++i) {
    const nlohmann::json& c = doc["grasps"][i];
    Expected<HandPose> hand = HandPoseFromJson(c, context + ".grasps[" + std::to_string(i) + "]");
    if (!hand.ok() && c.is_object() && c.value("feasible", true) == false) {
      // An infeasible candidate may carry no pose at all: it fails, it is not bad input.
      GraspCandidateScore failed;
      failed.hand = c.value("hand", std::string("?"));
      failed.feasible = false;
      failed.time_ms = c.contains("time_ms") && c["time_ms"].is_number() ? c["time_ms"].get<double>() : 0.0;
      failed.checks.push_back({"feasible", false, 0.0, 1.0, "sq-grasp found no feasible pose"});
      s.candidates.push_back(failed);
      continue;
    }
    if (!hand.ok()) return hand.status();
    s.candidates.push_back(ScoreHand(truth, table, *hand, o, &surface));
  }
  if (s.best >= static_cast<int>(s.candidates.size())) return InvalidInput(context + ".best: no such candidate");
  s.passed = s.best >= 0 && s.candidates[s.best].passed;
  return s;
}

}  // namespace

}  // namespace sq
