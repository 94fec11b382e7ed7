// ScoreFitParts and ScorePartsGraspDocument (score.h): the fit of a multi-superquadric model
// scored as the union of its parts, and a grasp on one part judged on that part's true region.
#include <algorithm>
#include <limits>
#include <numeric>
#include <string>

#include "sq/core/superquadric_union.h"
#include "sq/eval/score.h"
#include "sq/metrics/metrics.h"
#include "sq/io/json_io.h"
#include "score_internal.h"

namespace sq {

FitScore ScoreFitParts(const TrueShape& truth, const std::vector<Superquadric>& parts, const FitScoreOptions& o) {
  if (parts.size() == 1) return ScoreFit(truth, parts[0], o);
  FitScore s;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (parts.empty()) {
    s.chamfer_m = s.chamfer_truth_to_fit_m = s.chamfer_fit_to_truth_m = nan;
    return s;
  }
  // The same sampling plan as ScoreFit, with the union's surface in place of the superquadric's.
  const std::size_t n = std::max(o.chamfer_query_samples, o.chamfer_reference_samples);
  const auto truth_ref = truth.SampleSurface(n, o.seed);
  const auto fit_ref = SampleUnionSurface(parts, n, o.seed + 1);
  const std::size_t q = std::min(o.chamfer_query_samples, fit_ref.size());
  const std::vector<Vector3d> truth_query(truth_ref.begin(), truth_ref.begin() + o.chamfer_query_samples);
  const std::vector<Vector3d> fit_query(fit_ref.begin(), fit_ref.begin() + q);
  s.chamfer_truth_to_fit_m = score_internal::Mean(NearestNeighbourDistances(fit_ref, truth_query));
  s.chamfer_fit_to_truth_m = score_internal::Mean(NearestNeighbourDistances(truth_ref, fit_query));
  s.chamfer_m = 0.5 * (s.chamfer_truth_to_fit_m + s.chamfer_fit_to_truth_m);

  Vector3d flo = Vector3d::Constant(std::numeric_limits<double>::infinity()), fhi = -flo;
  for (const auto& p : fit_ref) {
    flo = flo.cwiseMin(p);
    fhi = fhi.cwiseMax(p);
  }
  const Vector3d grow = 0.02 * (fhi - flo);
  const Vector3d lo = truth.lower().cwiseMin(flo - grow), hi = truth.upper().cwiseMax(fhi + grow);
  s.iou = MonteCarloIou([&](const Vector3d& p) { return truth.Contains(p); },
                        [&](const Vector3d& p) { return InsideAnyPart(parts, p); }, lo, hi, o.iou_samples, o.seed + 4);

  // The union's extent along the true box axes.
  const Matrix3d rt = truth.box_rotation();
  Vector3d plo = Vector3d::Constant(std::numeric_limits<double>::infinity()), phi = -plo;
  for (const auto& p : fit_ref) {
    const Vector3d c = rt.transpose() * p;
    plo = plo.cwiseMin(c);
    phi = phi.cwiseMax(c);
  }
  s.size_true_m = truth.box_size();
  s.size_fit_m = 0.5 * (phi - plo);
  s.size_error_max_m = (s.size_fit_m - s.size_true_m).cwiseAbs().maxCoeff();
  s.center_error_m = (rt * (0.5 * (phi + plo)) - truth.box_center()).norm();
  s.centroid_error_m = nan;
  s.axis_error_rad = nan;
  return s;
}

std::vector<int> AssignToNearestPart(const std::vector<Superquadric>& parts, const std::vector<Vector3d>& points,
                                     std::size_t part_samples, std::uint64_t seed) {
  std::vector<int> label(points.size(), 0);
  std::vector<double> best(points.size(), std::numeric_limits<double>::infinity());
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const auto d = NearestNeighbourDistances(SampleSurfaceUniform(parts[k], part_samples, seed + 7919 * k), points);
    for (std::size_t i = 0; i < points.size(); ++i)
      if (d[i] < best[i]) {
        best[i] = d[i];
        label[i] = static_cast<int>(k);
      }
  }
  return label;
}

namespace {

// Replaces the check `name` of a candidate score (value, limit and verdict).
void SetCheck(GraspCandidateScore& s, const std::string& name, bool passed, double value, const std::string& reason) {
  for (auto& c : s.checks)
    if (c.name == name) {
      c.passed = passed;
      c.value = value;
      c.reason = passed ? std::string() : reason;
    }
}

}  // namespace

Expected<GraspScore> ScorePartsGraspDocument(const TrueShape& truth, const Plane& table, const nlohmann::json& doc,
                                             const GraspScoreOptions& o, const std::string& context,
                                             const std::vector<Vector3d>* surface_samples) {
  std::vector<Vector3d> drawn;
  if (surface_samples == nullptr) drawn = truth.SampleSurface(o.surface_samples, o.seed + 1);
  const std::vector<Vector3d>& surface = surface_samples ? *surface_samples : drawn;
  Expected<GraspScore> scored = ScoreGraspDocument(truth, table, doc, o, context, &surface);
  if (!scored.ok() || !doc.contains("parts") || !doc["parts"].is_array() || doc["parts"].size() < 2) return scored;
  auto parts = ModelPartsFromJson(doc, context);
  if (!parts.ok()) return parts.status();
  GraspScore s = *scored;
  const std::vector<int> label = AssignToNearestPart(*parts, surface, 4000, o.seed + 2);
  const nlohmann::json& grasps = doc["grasps"];
  for (std::size_t i = 0; i < s.candidates.size(); ++i) {
    const nlohmann::json& c = grasps[i];
    if (!c.is_object() || !c.contains("part") || !c["part"].is_number_integer()) continue;
    const int part = c["part"].get<int>();
    const std::string where = context + ".grasps[" + std::to_string(i) + "].part";
    if (part < 0 || part >= static_cast<int>(parts->size()))
      return InvalidInput(where + ": no such part (the model has " + std::to_string(parts->size()) + ")");
    GraspCandidateScore& k = s.candidates[i];
    k.part = part;
    Expected<HandPose> hand = HandPoseFromJson(c, context + ".grasps[" + std::to_string(i) + "]");
    if (!hand.ok()) continue;  // an infeasible candidate without a pose: already failed
    const Vector3d normal = score_internal::PalmNormal(*hand);  // as ScoreHand takes it
    // The width the hand closes on, as ScoreHand measures it (ClosingDirectionOf), on the part's region.
    const score_internal::ClosingDirection across = score_internal::ClosingDirectionOf(*hand, normal, o.aperture_m);
    Vector3d sum = Vector3d::Zero();
    for (std::size_t j = 0; j < surface.size(); ++j) {
      if (label[j] != part) continue;
      ++k.part_region_samples;
      sum += surface[j];
    }
    const std::string subject = "part " + std::to_string(part);
    if (k.part_region_samples == 0) {
      k.offset_m = k.width_m = std::numeric_limits<double>::infinity();
      SetCheck(k, "centred", false, k.offset_m, subject + " models no true surface");
      SetCheck(k, "width", false, k.width_m, subject + " models no true surface");
    } else {
      const Vector3d delta = hand->ellipsoid.center - sum / static_cast<double>(k.part_region_samples);
      k.offset_along_normal_m = delta.dot(normal);
      k.offset_m = (delta - k.offset_along_normal_m * normal).norm();
      // +inf when none of the region lies within the grip box.
      k.width_m = score_internal::WidthAlong(surface, across, [&](std::size_t j) { return label[j] == part; })
                      .value_or(std::numeric_limits<double>::infinity());
      SetCheck(k, "centred", k.offset_m <= o.max_offset_m, k.offset_m,
               "hand centre is " + std::to_string(k.offset_m * 1000.0) + " mm off the centroid of " + subject +
                   "'s true region across the palm");
      SetCheck(k, "width", k.width_m <= across.aperture_m, k.width_m,
               score_internal::WidthReason(subject + "'s true region", k.width_m, across));
    }
    k.passed = std::all_of(k.checks.begin(), k.checks.end(), [](const ScoreCheck& x) { return x.passed; });
  }
  s.passed = s.best >= 0 && s.candidates[s.best].passed;
  return s;
}

}  // namespace sq
