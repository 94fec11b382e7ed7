// ScoreFitParts (score.h): the fit scores of a multi-superquadric model, as the union of its parts.
#include <algorithm>
#include <limits>
#include <numeric>

#include "sq/metrics.h"
#include "sq/parts_model.h"
#include "sq/score.h"

namespace sq {
namespace {

double Mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

}  // namespace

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
  s.chamfer_truth_to_fit_m = Mean(NearestNeighbourDistances(fit_ref, truth_query));
  s.chamfer_fit_to_truth_m = Mean(NearestNeighbourDistances(truth_ref, fit_query));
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

}  // namespace sq
