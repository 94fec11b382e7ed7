// FitSuperquadric in the steps of sq/fit/fit.h: validation, the points (subset, sparse rejection,
// denoising, dense core), normalisation, the candidates and the final solve on the normalised
// problem (NormalisedFit), and the result in the cloud's frame; also the options' names and
// validation. The solvers are in fit_ipopt.cpp and fit_ceres.cpp, the residuals in fit_cost.cpp.
#include "sq/fit/fit.h"

#include <algorithm>
#include <chrono>
#include <memory>
#include <cmath>
#include <numeric>
#include <random>

#include <Eigen/Eigenvalues>

#include "fit_coverage.h"
#include "fit_mixture.h"
#include "fit_problem.h"
#include "sq/core/random_subset.h"
#include "sq/fit/fit_support.h"
#include "sq/io/json_io.h"

namespace sq {
namespace {

template <typename Enum, std::size_t N>
Expected<Enum> ParseName(const std::string& name, const char* what, const char* (*to_name)(Enum),
                         const Enum (&values)[N]) {
  std::string choices;
  for (Enum v : values) {
    if (name == to_name(v)) return v;
    choices += std::string(choices.empty() ? "" : ", ") + to_name(v);
  }
  return InvalidArgument(std::string("unknown ") + what + " '" + name + "' (expected one of: " + choices + ")");
}

}  // namespace

const char* FitCostName(FitCost c) {
  switch (c) {
    case FitCost::kEuclidean: return "euclidean";
    case FitCost::kRadial: return "radial";
    case FitCost::kEq2: return "eq2";
    case FitCost::kFe1: return "fe1";
  }
  return "?";
}
const char* FitSolverName(FitSolver s) {
  switch (s) {
    case FitSolver::kIpopt: return "ipopt";
    case FitSolver::kCeres: return "ceres";
    case FitSolver::kLm: return "lm";
  }
  return "?";
}
const char* FitLossName(FitLoss l) {
  switch (l) {
    case FitLoss::kNone: return "none";
    case FitLoss::kCauchy: return "cauchy";
    case FitLoss::kHuber: return "huber";
  }
  return "?";
}
const char* FitPriorName(FitPrior p) {
  switch (p) {
    case FitPrior::kNone: return "none";
    case FitPrior::kBox: return "box";
    case FitPrior::kCylinder: return "cylinder";
    case FitPrior::kSphere: return "sphere";
  }
  return "?";
}
const char* FitHessianName(FitHessian h) { return h == FitHessian::kLbfgs ? "lbfgs" : "gauss-newton"; }

Expected<FitCost> ParseFitCost(const std::string& n) {
  static const FitCost v[] = {FitCost::kEuclidean, FitCost::kRadial, FitCost::kEq2, FitCost::kFe1};
  return ParseName(n, "cost", FitCostName, v);
}
Expected<FitSolver> ParseFitSolver(const std::string& n) {
  static const FitSolver v[] = {FitSolver::kLm, FitSolver::kCeres, FitSolver::kIpopt};
  return ParseName(n, "solver", FitSolverName, v);
}
Expected<FitLoss> ParseFitLoss(const std::string& n) {
  static const FitLoss v[] = {FitLoss::kNone, FitLoss::kCauchy, FitLoss::kHuber};
  return ParseName(n, "loss", FitLossName, v);
}
Expected<FitPrior> ParseFitPrior(const std::string& n) {
  static const FitPrior v[] = {FitPrior::kNone, FitPrior::kBox, FitPrior::kCylinder, FitPrior::kSphere};
  return ParseName(n, "prior", FitPriorName, v);
}
Expected<FitHessian> ParseFitHessian(const std::string& n) {
  static const FitHessian v[] = {FitHessian::kLbfgs, FitHessian::kGaussNewton};
  return ParseName(n, "hessian", FitHessianName, v);
}

Status ValidateFitOptions(const FitOptions& o) {
  const FitOptions::Solve& solve = o.solve;
  const FitOptions::Candidates& candidates = o.candidates;
  const FitOptions::Robust& robust = o.robust;
  const FitOptions::Coverage& coverage = o.coverage;
  if (!(o.loss.scale > 0.0 && o.loss.scale <= 1.0)) return InvalidArgument("loss.scale: expected a value in (0, 1]");
  if (!(o.exponents.min > 0.0 && o.exponents.min < o.exponents.max && o.exponents.max < 2.0))
    return InvalidArgument("exponents.min, exponents.max: expected 0 < min < max < 2");
  if (o.sampling.max_points != 0 && o.sampling.max_points < 11)
    return InvalidArgument("sampling.max_points: expected 0 (all) or >= 11");
  if (candidates.points < 11) return InvalidArgument("candidates.points: expected >= 11");
  if (!(candidates.start_epsilon1 > 0.0 && candidates.start_epsilon1 < 2.0 && candidates.start_epsilon2 > 0.0 &&
        candidates.start_epsilon2 < 2.0))
    return InvalidArgument("candidates.start_epsilon1, candidates.start_epsilon2: expected values in (0, 2)");
  if (o.sparse.neighbours < 0) return InvalidArgument("sparse.neighbours: expected >= 0");
  if (!(o.sparse.factor > 1.0)) return InvalidArgument("sparse.factor: expected > 1");
  if (!(o.sparse.min_component_share >= 0.0 && o.sparse.min_component_share < 1.0))
    return InvalidArgument("sparse.min_component_share: expected a value in [0, 1)");
  if (!(o.denoise.neighbours == 0 || o.denoise.neighbours >= 6))
    return InvalidArgument("denoise.neighbours: expected 0 (off) or >= 6");
  if (!(o.denoise.min_noise >= 0.0)) return InvalidArgument("denoise.min_noise: expected >= 0");
  if (!(candidates.pinched_start == 0.0 || (candidates.pinched_start > 1.0 && candidates.pinched_start < 2.0)))
    return InvalidArgument("candidates.pinched_start: expected 0 or a value in (1, 2)");
  if (!(candidates.diamond_epsilon2 > 1.0 && candidates.diamond_epsilon2 <= 2.0))
    return InvalidArgument("candidates.diamond_epsilon2: expected a value in (1, 2]");
  if (!(o.size_prior.weight >= 0.0)) return InvalidArgument("size_prior.weight: expected >= 0");
  if (solve.euclidean_rounds < 1) return InvalidArgument("solve.euclidean_rounds: expected >= 1");
  if (candidates.iterations < 1) return InvalidArgument("candidates.iterations: expected >= 1");
  if (!(candidates.tolerance > 0.0)) return InvalidArgument("candidates.tolerance: expected > 0");
  if (robust.enabled && solve.cost == FitCost::kEuclidean)
    return InvalidArgument("robust.enabled: not available with the euclidean cost (both weight the residuals)");
  if (robust.rounds < 1) return InvalidArgument("robust.rounds: expected >= 1");
  if (robust.iterations < 1) return InvalidArgument("robust.iterations: expected >= 1");
  if (!(robust.tolerance > 0.0)) return InvalidArgument("robust.tolerance: expected > 0");
  if (robust.switch_points != 0 && robust.switch_points < 11)
    return InvalidArgument("robust.switch_points: expected 0 (all) or >= 11");
  if (robust.core_neighbours < 1) return InvalidArgument("robust.core_neighbours: expected >= 1");
  if (!(robust.core_factor == 0.0 || robust.core_factor > 1.0))
    return InvalidArgument("robust.core_factor: expected 0 (off) or > 1");
  if (!(robust.core_min_share >= 0.0 && robust.core_min_share < 1.0))
    return InvalidArgument("robust.core_min_share: expected a value in [0, 1)");
  if (solve.max_iterations < 1) return InvalidArgument("solve.max_iterations: expected >= 1");
  if (!(solve.tolerance > 0.0)) return InvalidArgument("solve.tolerance: expected > 0");
  if (!(o.support.weight > 0.0)) return InvalidArgument("support.weight: expected > 0");
  if (o.support.plane.has_value() && !(o.support.plane->normal.allFinite() && std::isfinite(o.support.plane->offset) &&
                                       std::abs(o.support.plane->normal.norm() - 1.0) < 1e-6))
    return InvalidArgument("support.plane: expected a unit normal and a finite offset");
  if (coverage.viewpoint.has_value() && !coverage.viewpoint->allFinite())
    return InvalidArgument("coverage.viewpoint: expected a finite point");
  if (coverage.suggested_viewpoint.has_value() && !coverage.suggested_viewpoint->allFinite())
    return InvalidArgument("coverage.suggested_viewpoint: expected a finite point");
  if (!(coverage.weight > 0.0)) return InvalidArgument("coverage.weight: expected > 0");
  if (!(solve.clamp_factor == 0.0 || solve.clamp_factor > 1.0))
    return InvalidArgument("solve.clamp_factor: expected 0 or > 1");
  if (coverage.samples < 1 || coverage.samples > 32) return InvalidArgument("coverage.samples: expected 1 to 32");
  if (!(coverage.dead_zone >= 0.0)) return InvalidArgument("coverage.dead_zone: expected >= 0");
  if (!(coverage.cap > 0.0 && coverage.cap <= 1.0)) return InvalidArgument("coverage.cap: expected a value in (0, 1]");
  return Status::Ok();
}

namespace {

// The share by which the fit with the hidden depth freed must lower the evidence cost (the points'
// distances plus coverage) of the bounded one to replace it (NormalisedFit::FreeDepthIfEvident).
// Not 0.5: end-on and top-down views with 20 % outliers in the ball stay bounded (tuning
// generators endon / tower, sphere20, p90 4.56 / 8.33 mm against 3.02 / 6.16 camera not given,
// tower 10.67 against 6.73 given). Judged in the fe1 cost at 0.5 instead, the tuning p90 differ
// only for the face-on plates at 2 mm noise (6.86 mm against 6.72, max 44.99 against 7.78, camera
// not given) and the towers at 1 mm noise (19.87 mm against 8.90, camera given) (fit_generators_bench,
// tuning generators x clean,noise1,noise2,bbox10,shell10,sphere20, viewpoint=0 and 1).
constexpr double kDepthEvidence = 0.4;
// A freed solve is repeated from its result, with the visible samples refreshed, while that halves
// its cost again (NormalisedFit::FreeDepthIfEvident).
constexpr double kFreedRepeatGain = 0.5;

// The points' mean and covariance (divided by n), from one pass over every point: the moments about
// the first point (which keep the sums exact for a far-off cloud), in scalars. `finite` is false
// when a sum is not finite, which a non-finite point makes happen.
struct CloudMoments {
  Vector3d mean;
  Matrix3d covariance;
  bool finite = true;
};

CloudMoments ComputeMoments(const std::vector<Vector3d>& points) {
  const Vector3d origin = points.empty() ? Vector3d::Zero() : points.front();  // none: NaN moments
  double s[3] = {0.0, 0.0, 0.0}, xx = 0.0, xy = 0.0, xz = 0.0, yy = 0.0, yz = 0.0, zz = 0.0;
  for (const Vector3d& p : points) {
    const double x = p.x() - origin.x(), y = p.y() - origin.y(), z = p.z() - origin.z();
    s[0] += x;
    s[1] += y;
    s[2] += z;
    xx += x * x;
    xy += x * y;
    xz += x * z;
    yy += y * y;
    yz += y * z;
    zz += z * z;
  }
  CloudMoments m;
  m.finite = std::isfinite(s[0] + s[1] + s[2] + xx + yy + zz);
  const double n = static_cast<double>(points.size());
  const Vector3d mean = Vector3d(s[0], s[1], s[2]) / n;
  m.covariance << xx, xy, xz, xy, yy, yz, xz, yz, zz;
  m.covariance = m.covariance / n - mean * mean.transpose();
  m.mean = origin + mean;
  return m;
}

// The standard deviations along the principal axes of `covariance`, decreasing; with `axes`, those
// axes (columns, signs as the eigensolver leaves them).
Vector3d PrincipalSpread(const Matrix3d& covariance, Matrix3d* axes = nullptr) {
  const Eigen::SelfAdjointEigenSolver<Matrix3d> eig(
      covariance, axes != nullptr ? Eigen::ComputeEigenvectors : Eigen::EigenvaluesOnly);  // ascending
  Vector3d std_dev;
  for (int k = 0; k < 3; ++k) {
    std_dev[k] = std::sqrt(std::max(0.0, eig.eigenvalues()[2 - k]));
    if (axes != nullptr) axes->col(k) = eig.eigenvectors().col(2 - k);
  }
  return std_dev;
}

struct PrincipalAxes {
  Vector3d centroid;
  Matrix3d axes;         // columns: principal directions, decreasing variance, det +1
  Vector3d std_dev;      // along those axes, decreasing
};

PrincipalAxes ComputePrincipalAxes(const std::vector<Vector3d>& points) {
  PrincipalAxes pa;
  const CloudMoments m = ComputeMoments(points);
  pa.centroid = m.mean;
  pa.std_dev = PrincipalSpread(m.covariance, &pa.axes);
  for (int k = 0; k < 2; ++k) {
    // A sign that turns with the cloud (so the start, and the result, do not depend on the
    // frame): the third moment along the axis positive.
    double skew = 0.0;
    for (const Vector3d& p : points) {
      const double t = pa.axes.col(k).dot(p - pa.centroid);
      skew += t * t * t;
    }
    if (skew < 0.0) pa.axes.col(k) = -pa.axes.col(k);
  }
  pa.axes.col(2) = pa.axes.col(0).cross(pa.axes.col(1));
  return pa;
}

// The q-quantile of v (v is reordered).
double Quantile(std::vector<double>& v, double q) {
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// `count` indices of [0, n) drawn without replacement (deterministic in seed), in increasing order.
std::vector<std::size_t> RandomSubset(std::size_t n, std::size_t count, std::uint64_t seed) {
  if (count >= n) {
    std::vector<std::size_t> all(n);
    std::iota(all.begin(), all.end(), 0);
    return all;
  }
  std::vector<std::size_t> idx = internal::RandomPermutationPrefix(n, count, seed);
  std::sort(idx.begin(), idx.end());
  return idx;
}

// The exponents' bounds: the prior's, or [min, max] without one.
void EpsilonBounds(const FitOptions::Exponents& e, Eigen::Vector2d* lo, Eigen::Vector2d* hi) {
  switch (e.prior) {
    case FitPrior::kNone:
      *lo << e.min, e.min;
      *hi << e.max, e.max;
      return;
    case FitPrior::kBox: *lo << 0.05, 0.05; *hi << 0.6, 0.6; return;
    case FitPrior::kCylinder: *lo << 0.05, 0.8; *hi << 0.3, 1.2; return;
    case FitPrior::kSphere: *lo << 1.0 - 1e-6, 1.0 - 1e-6; *hi << 1.0 + 1e-6, 1.0 + 1e-6; return;
  }
}

// The rotation vector of the cyclic permutation that makes principal axis `k` the object's z.
Vector3d PermutationRotationVector(int k) {
  Matrix3d m = Matrix3d::Zero();  // columns: object x, y, z in the principal frame
  for (int c = 0; c < 3; ++c) m((k + 1 + c) % 3, c) = 1.0;
  return RotationVectorFromRotation(m);
}

// The EMS candidate of x: when the two x-y sizes are within a ratio 0.6-1.4, the same fit turned
// 45 degrees about z with e2 -> 2 - e2 and the x-y sizes set to the 45 degree radius
// 2^((1 - e2) / 2) a (a nearly equal solid in another basin).
std::optional<FitVector> TurnedCandidate(const FitVector& x) {
  const double ratio = x[kFitSize] / x[kFitSize + 1];
  if (ratio < 0.6 || ratio > 1.4) return std::nullopt;
  FitVector turned = x;
  const double e2 = x[kFitEpsilon + 1];
  turned.segment<2>(kFitSize) *= std::pow(2.0, 0.5 * (1.0 - e2));
  turned[kFitEpsilon + 1] = 2.0 - e2;
  const Matrix3d r = RotationFromRotationVector(x.segment<3>(kFitRotation)) *
                     RotationFromRotationVector(Vector3d(0.0, 0.0, M_PI / 4.0));
  turned.segment<3>(kFitRotation) = RotationVectorFromRotation(r);
  return turned;
}

}  // namespace

Status ValidateFitCloud(const std::vector<Vector3d>& points) {
  if (points.size() < 11)
    return InvalidInput("too few points: " + std::to_string(points.size()) + " (a superquadric has 11 parameters)");
  const CloudMoments m = ComputeMoments(points);  // one pass over every point
  if (!m.finite)
    for (const Vector3d& p : points)
      if (!p.allFinite()) return InvalidInput("non-finite point");
  const Vector3d std_dev = PrincipalSpread(m.covariance);
  // Degenerate geometry from the spread along the principal axes, relative to the largest one.
  const double magnitude = std::max(m.mean.cwiseAbs().maxCoeff(), 1e-300);
  if (std_dev[0] == 0.0 || std_dev[0] < 1e-12 * magnitude)
    return InvalidInput("all " + std::to_string(points.size()) + " points are equal");
  if (std_dev[1] < 1e-6 * std_dev[0]) return InvalidInput("the points are collinear");
  if (std_dev[2] < 1e-4 * std_dev[0])
    return InvalidInput("the points are planar (thickness below 0.01 % of their extent)");
  return Status::Ok();
}

namespace {

// The extent of the points along each column of `axes` measured from `origin`, between their
// 2 % and 98 % quantiles (the object, not a few stray points): half its length and its middle.
void QuantileExtents(const std::vector<Vector3d>& points, const Matrix3d& axes, const Vector3d& origin, Vector3d* half,
                     Vector3d* mid) {
  std::vector<double> c(points.size());
  for (int k = 0; k < 3; ++k) {
    for (std::size_t i = 0; i < points.size(); ++i) c[i] = axes.col(k).dot(points[i] - origin);
    const double lo = Quantile(c, 0.02), hi = Quantile(c, 0.98);
    (*half)[k] = 0.5 * (hi - lo);
    (*mid)[k] = 0.5 * (hi + lo);
  }
}

// The start x with every size that reaches more than `factor` times beyond the points (2 % / 98 %
// quantiles along that model axis) cut back to the points' half-extent there, and the centre moved
// to their middle; nullopt when no size reaches that far. Nothing in the data term holds a hidden
// side, and the candidates are solved without the coverage term, so a hidden depth can grow far
// behind the data (a thin box seen face-on); with a viewpoint the term's bounded loss has no
// gradient left that far to pull it back, without one only the size prior pulls at all.
std::optional<FitVector> ClampedToData(const FitVector& x, const std::vector<Vector3d>& q, double factor) {
  const FitFrame frame(x);
  Vector3d half, mid;
  QuantileExtents(q, frame.rotation, frame.center, &half, &mid);
  FitVector out = x;
  bool clamped = false;
  for (int k = 0; k < 3; ++k) {
    if (!(frame.size[k] > factor * half[k]) || !(half[k] > 0.0)) continue;
    out[kFitSize + k] = half[k];
    out.segment<3>(kFitCenter) += frame.rotation.col(k) * mid[k];
    clamped = true;
  }
  if (!clamped) return std::nullopt;
  return out;
}

// Step 1: the points of the fit.
struct FitPoints {
  std::vector<Vector3d> used;   // the points every solve sees: the subset, sparse points dropped, denoised
  std::vector<Vector3d> given;  // `used` as given when the denoising moved them (else empty)
  std::vector<Vector3d> core;   // the dense core the robust start comes from (empty: `used`)
  const std::vector<Vector3d>& init() const { return core.empty() ? used : core; }
};

// The deterministic random subset of FitOptions::sampling, without the sparse points
// (FitOptions::sparse) unless dropping them would leave too little to fit.
std::vector<Vector3d> SubsetWithoutSparsePoints(const PointCloud& cloud, const FitOptions& o, FitResult* result) {
  const std::size_t max_points = o.sampling.max_points;
  const std::size_t n_use = max_points == 0 ? cloud.size() : std::min(max_points, cloud.size());
  std::vector<Vector3d> used;
  used.reserve(n_use);
  for (std::size_t i : RandomSubset(cloud.size(), n_use, o.sampling.seed)) used.push_back(cloud.points[i]);
  if (o.sparse.neighbours > 0) {
    const std::vector<bool> sparse =
        internal::OutlierPoints(used, o.sparse.neighbours, o.sparse.factor, o.sparse.min_component_share);
    std::vector<Vector3d> dense;
    dense.reserve(used.size());
    for (std::size_t i = 0; i < used.size(); ++i)
      if (!sparse[i]) dense.push_back(used[i]);
    // Keep everything when rejection would leave too little to fit (or a degenerate remainder).
    if (dense.size() >= 11 && ValidateFitCloud(dense).ok()) {
      result->sparse_dropped = used.size() - dense.size();
      used = std::move(dense);
    }
  }
  return used;
}

FitPoints SelectPoints(const PointCloud& cloud, const FitOptions& o, FitResult* result) {
  FitPoints points;
  points.used = SubsetWithoutSparsePoints(cloud, o, result);
  result->points_used = points.used.size();
  // Denoising (FitOptions::denoise): the solves see the moved points, the reported distances are
  // measured on the points as given.
  if (o.denoise.neighbours > 0 && !o.robust.enabled) {
    internal::DenoisedPoints denoised = internal::DenoisePoints(points.used, o.denoise.neighbours, o.denoise.min_noise);
    result->noise_sigma = denoised.noise_sigma;
    result->denoised = denoised.applied;
    if (denoised.applied) {
      points.given = std::move(points.used);
      points.used = std::move(denoised.points);
    }
  }
  // With the outlier model the initial frame, extents and candidates come from the dense core
  // (FitOptions::robust.core_factor); the mixture then weighs all the used points.
  const FitOptions::Robust& robust = o.robust;
  if (robust.enabled && robust.core_factor > 0.0) {
    const std::vector<Vector3d>& used = points.used;
    points.core = internal::DenseCore(used, robust.core_neighbours, robust.core_factor);
    if (points.core.size() < 11 || !ValidateFitCloud(points.core).ok() ||
        static_cast<double>(used.size() - points.core.size()) <
            robust.core_min_share * static_cast<double>(used.size()))
      points.core.clear();
  }
  return points;
}

// Step 2: the points in the normalised frame, q = A^T (p - c0) / s, with A and c0 the principal
// axes and centroid of the initialisation points and s their largest robust half-extent.
struct NormalisedPoints {
  PrincipalAxes frame;
  double scale = 1.0;               // s, cloud units
  std::vector<Vector3d> q, q_init;  // the used and the initialisation points
  Vector3d half, mid;               // robust half-extents and middles of q_init along the axes
};

Expected<NormalisedPoints> Normalise(const FitPoints& points) {
  const std::vector<Vector3d>& used = points.used;
  const std::vector<Vector3d>& init = points.init();
  NormalisedPoints n;
  n.frame = ComputePrincipalAxes(init);
  const PrincipalAxes& pa = n.frame;
  n.q.resize(used.size());
  n.q_init.resize(init.size());
  for (std::size_t i = 0; i < used.size(); ++i) n.q[i] = pa.axes.transpose() * (used[i] - pa.centroid);
  for (std::size_t i = 0; i < init.size(); ++i) n.q_init[i] = pa.axes.transpose() * (init[i] - pa.centroid);
  QuantileExtents(n.q_init, Matrix3d::Identity(), Vector3d::Zero(), &n.half, &n.mid);
  n.scale = n.half.maxCoeff();
  if (!(n.scale > 0.0)) return InvalidInput("the points have no extent");
  for (Vector3d& p : n.q) p /= n.scale;
  for (Vector3d& p : n.q_init) p /= n.scale;
  n.half /= n.scale;
  n.mid /= n.scale;
  return n;
}

// A candidate initial guess after its solves: the outcome, and its index among the candidates.
struct Candidate {
  internal::SolveOutcome outcome;
  int index = 0;
};

// The candidates' result: the start of the final solve and the usable candidates, cheapest first
// (empty without restarts).
struct CandidateRanking {
  FitVector best;
  std::vector<Candidate> ranked;
};

// The normalised problem of one fit (Eq. 2 with the options' residual form, robust loss, bounds
// and extra terms) and the solves of steps 3 and 4 on it.
class NormalisedFit {
 public:
  // `camera`: the camera in the normalised frame (given or estimated), unset = none.
  NormalisedFit(const FitOptions& o, const NormalisedPoints& n, const std::optional<Vector3d>& camera);

  // Step 3: the candidate initial guesses, solved on a small subset and ranked.
  CandidateRanking RankCandidates(FitResult* result);
  // Step 4: the final solve on all the used points from the best candidate, with the outlier
  // model's EM rounds first when FitOptions::robust is enabled.
  internal::SolveOutcome SolveFinal(const CandidateRanking& candidates, FitResult* result);

 private:
  // One solve from `start` (clamped to the bounds): `rounds` fixed-point rounds of the kEuclidean
  // weights, one solve otherwise; the coverage samples are refreshed at each round's start.
  internal::SolveOutcome Solve(const FitVector& start, int rounds);
  // The principal-axis guess with axis `k` as the object's z.
  FitVector StartForAxis(int k) const;
  // With a viewpoint: the candidates ranked again by data plus coverage, each with its own
  // visible samples.
  void RankWithCoverage(std::vector<Candidate>* ranked);
  // The outlier model (fit_mixture.cpp): EM rounds from `start`, then candidate switching (EMS).
  // Returns the likeliest solution; leaves its weights in the problem.
  FitVector FitMixture(const FitVector& start, const std::vector<Candidate>& ranked, FitResult* result);
  // `robust.rounds` EM rounds from `start`: E-step, weighted solve, on `early` but the last round,
  // which is on all the points. Returns the solution and sets the mean log-likelihood of all the
  // points under the final mixture.
  FitVector MixtureRounds(const FitVector& start, const std::vector<Vector3d>& early, internal::MixtureState* state,
                          double* log_likelihood);
  // The size prior's lambda (FitOptions::size_prior) from the spread of the points around `best`.
  void SetSizePrior(const FitVector& best, const internal::MixtureState& mixture);
  // The hidden-depth bound (FitOptions::solve.depth_bound) towards `camera`.
  void SetDepthBound(const Vector3d& camera);
  // The final solve's alternatives: the turned start of a diamond
  // (FitOptions::candidates.diamond_epsilon2) and the cut-back start (FitOptions::solve.clamp_factor).
  internal::SolveOutcome TryAlternatives(internal::SolveOutcome final_solve, FitResult* result);
  // The final solve again without the hidden-depth bound, kept when the points show the depth
  // (FreeDepthIfEvident in fit.cpp).
  internal::SolveOutcome FreeDepthIfEvident(const internal::SolveOutcome& bounded);
  // The data cost at a and at b in distance: the mean robust loss of the points' first-order
  // Euclidean distances (radial distance times the cosine of EuclideanWeights), without the points
  // 3 loss scales or more from both surfaces.
  void EvidenceCosts(const FitVector& a, const FitVector& b, double* cost_a, double* cost_b) const;
  // The coverage term at x with the samples frozen by the last Refresh (0 without a viewpoint).
  double CoverageCost(const FitVector& x) const;

  const FitOptions& o_;
  const NormalisedPoints& n_;
  internal::FitProblem problem_;
  // The visible-coverage term (fit_coverage.h) over all the used points; null without a viewpoint.
  std::unique_ptr<internal::CoverageTerm> coverage_;
  Eigen::Vector2d eps_start_;
  Vector3d size_start_;
  internal::MixtureState mixture_;  // the outlier model's final state (FitOptions::robust)
};

NormalisedFit::NormalisedFit(const FitOptions& o, const NormalisedPoints& n, const std::optional<Vector3d>& camera)
    : o_(o), n_(n) {
  const PrincipalAxes& pa = n.frame;
  problem_.cost = o.solve.cost;
  problem_.loss = o.loss.kind;
  problem_.loss_scale = o.loss.scale;
  problem_.max_iterations = o.solve.max_iterations;
  problem_.tolerance = o.solve.tolerance;
  problem_.hessian = o.solve.ipopt_hessian;
  // With the outlier model every solve holds the variables on their bounds (fit_lm.cpp
  // HeldBoundStep): the weighted EM solves spent a third of a 40 %-outlier fit's work on line
  // searches along a blocked step (fit_generators_bench robust=1 endon bbox20: 109 -> 46 kev).
  problem_.hold_bounds = o.robust.enabled;
  if (o.support.plane.has_value()) {
    // n . p + d with p = c0 + s A q: n' = A^T n, d' = (n . c0 + d) / s.
    const Plane& plane = *o.support.plane;
    problem_.plane = Plane{pa.axes.transpose() * plane.normal, (plane.SignedDistance(pa.centroid)) / n.scale};
    problem_.plane_weight = o.support.weight;
  }
  // The candidates are solved without the coverage term (from the crude starts, frozen visible
  // samples lead them into worse basins) but ranked with it; the final solve has it.
  const FitOptions::Coverage& c = o.coverage;
  if (camera.has_value()) {
    coverage_ = std::make_unique<internal::CoverageTerm>(n.q, *camera, c.samples, c.dead_zone, c.cap, c.weight);
    // An estimated direction is off by 10-25 degrees (fit_generators_bench): only the surface
    // facing it within 75 degrees counts. Not 0: a rounded box's clean view 1.64 mm against 0.68
    // (fit_test.cpp); not 0.42 or 0.6: 2 mm noise p90 3.3 -> 5.5 and 13.4 mm (tuning generators).
    if (!c.viewpoint.has_value()) coverage_->set_min_facing(0.25);
    if (o.solve.depth_bound) SetDepthBound(*camera);
  }
  Eigen::Vector2d eps_lo = Eigen::Vector2d::Zero(), eps_hi = Eigen::Vector2d::Zero();
  EpsilonBounds(o.exponents, &eps_lo, &eps_hi);
  // Bounds (method.md section 2): sizes up to 2x the largest half-extent, the centre within 2x of
  // it around the initial centre; rotation vectors are free within +-2 pi.
  problem_.lower << Vector3d::Constant(1e-3), eps_lo, n.mid - Vector3d::Constant(2.0), Vector3d::Constant(-2 * M_PI);
  problem_.upper << Vector3d::Constant(2.0), eps_hi, n.mid + Vector3d::Constant(2.0), Vector3d::Constant(2 * M_PI);
  eps_start_ =
      Eigen::Vector2d(o.candidates.start_epsilon1, o.candidates.start_epsilon2).cwiseMax(eps_lo).cwiseMin(eps_hi);
  // Partial views see only a shell: a zero extent along the view direction is no size guess.
  size_start_ = n.half.cwiseMax(Vector3d::Constant(0.1)).cwiseMin(Vector3d::Constant(1.0));
}

// The rule of FitOptions::solve.depth_bound, no semi-axis along the view runs away: with v the
// unit direction from the points' centroid (the normalised origin) to the camera, the centre's
// height v . t along it is at least the least height of the points (2 % quantile; with a plane, of
// the points and their feet on it) less the perspective gap r^2 / D, r the points' largest distance
// across v. A superquadric is centrally symmetric, so its far side lies as far below the centre as
// its near side above it (the support function h(R^T v) both ways); the data hold the near side at
// the visible front, so the model's reach along v, whichever semi-axes make it, is at most the
// visible depth reflected about that floor. The bound is lifted only where the points lie clearly
// nearer a deeper surface (their distance cost under 0.6 of the bounded one's, FreeDepthIfEvident),
// and never past the size bounds.
void NormalisedFit::SetDepthBound(const Vector3d& camera) {
  const double distance = camera.norm();
  if (!(distance > 0.0)) return;
  const Vector3d v = camera / distance;
  std::vector<double> height, across;
  height.reserve(2 * n_.q.size());
  across.reserve(n_.q.size());
  for (const Vector3d& p : n_.q) {
    const double h = v.dot(p);
    height.push_back(h);
    across.push_back((p - h * v).norm());
    if (problem_.plane.has_value()) {
      const Plane& plane = *problem_.plane;
      height.push_back(v.dot(p - plane.SignedDistance(p) * plane.normal));
    }
  }
  const double r = Quantile(across, 0.98);
  problem_.depth_direction = v;
  // Not min(this, front - r) (the silhouette: as deep as the view is wide): with noise the fe1
  // form grows a face-on slab to that depth (slab noise2 p90 30.6 -> 12.8 mm, fit_generators_bench).
  problem_.depth_floor = Quantile(height, 0.02) - r * r / distance;
  problem_.depth_weight = o_.support.weight;
}

internal::SolveOutcome NormalisedFit::Solve(const FitVector& start, int rounds) {
  const bool euclidean = o_.solve.cost == FitCost::kEuclidean;
  problem_.start = start.cwiseMax(problem_.lower).cwiseMin(problem_.upper);
  internal::SolveOutcome s;
  int iterations = 0;
  for (int round = 0; round < (euclidean ? rounds : 1); ++round) {
    if (euclidean) problem_.weights = internal::EuclideanWeights(*problem_.points, problem_.start);
    if (problem_.coverage != nullptr) coverage_->Refresh(problem_.start);
    switch (o_.solve.solver) {
      case FitSolver::kIpopt: s = internal::SolveWithIpopt(problem_); break;
      case FitSolver::kCeres: s = internal::SolveWithCeres(problem_); break;
      case FitSolver::kLm: s = internal::SolveWithLevenbergMarquardt(problem_); break;
    }
    iterations += s.iterations;
    if (!s.usable) break;
    problem_.start = s.x;
  }
  s.iterations = iterations;
  return s;
}

FitVector NormalisedFit::StartForAxis(int k) const {
  FitVector x;
  Vector3d size;
  for (int c = 0; c < 3; ++c) size[c] = size_start_[(k + 1 + c) % 3];
  x << size, eps_start_, n_.mid, PermutationRotationVector(k);
  return x;
}

bool CheaperCandidate(const Candidate& a, const Candidate& b) { return a.outcome.cost < b.outcome.cost; }

// Each principal axis as the object's z; then, when the two other sizes are within a ratio 0.6-1.4
// (EMS), the same fit turned 45 degrees about z with e2 -> 2 - e2 and the x-y sizes set to the
// 45 degree radius 2^((1 - e2) / 2) a. The best of them by the cost of Eq. 2 on the subset (plus
// coverage with a viewpoint) starts the final solve.
CandidateRanking NormalisedFit::RankCandidates(FitResult* result) {
  const FitOptions::Candidates& co = o_.candidates;
  CandidateRanking out;
  out.best = StartForAxis(0);
  if (!co.restarts) {
    result->restarts = 1;
    return out;
  }
  std::vector<Vector3d> q_small;
  for (std::size_t i : RandomSubset(n_.q_init.size(), std::min(co.points, n_.q_init.size()), o_.sampling.seed + 1))
    q_small.push_back(n_.q_init[i]);
  problem_.points = &q_small;
  problem_.tolerance = co.tolerance;
  problem_.max_iterations = co.iterations;
  std::vector<Candidate>& ranked = out.ranked;
  auto consider = [&](const FitVector& start) {
    Candidate c{Solve(start, 1), result->restarts++};
    if (c.outcome.usable) ranked.push_back(c);
    return c.outcome;
  };
  for (int k = 0; k < 3; ++k) {
    const internal::SolveOutcome s = consider(StartForAxis(k));
    if (!s.usable || o_.exponents.prior == FitPrior::kSphere) continue;
    if (const auto turned = TurnedCandidate(s.x)) consider(*turned);
    // A pinched section (e > 1) is not reached from (1, 1): the solve turns to the box-like
    // basin (FitOptions::candidates.pinched_start).
    if (co.pinched_start > 0.0) {
      FitVector pinched = StartForAxis(k);
      pinched.segment<2>(kFitEpsilon) =
          Eigen::Vector2d::Constant(co.pinched_start).cwiseMax(problem_.lower.segment<2>(kFitEpsilon)).cwiseMin(
              problem_.upper.segment<2>(kFitEpsilon));
      if (!pinched.segment<2>(kFitEpsilon).isApprox(eps_start_)) consider(pinched);
    }
  }
  // Stable order by cost (ties by index) so that the choice is deterministic.
  std::stable_sort(ranked.begin(), ranked.end(), CheaperCandidate);
  if (coverage_ != nullptr) RankWithCoverage(&ranked);
  if (!ranked.empty()) {
    out.best = ranked.front().outcome.x;
    result->best_candidate = ranked.front().index;
  }
  return out;
}

void NormalisedFit::RankWithCoverage(std::vector<Candidate>* ranked) {
  problem_.coverage = coverage_.get();
  for (Candidate& c : *ranked) {
    coverage_->Refresh(c.outcome.x);
    c.outcome.cost = internal::EvaluateFit(problem_, c.outcome.x, nullptr, nullptr);
  }
  problem_.coverage = nullptr;
  std::stable_sort(ranked->begin(), ranked->end(), CheaperCandidate);
}

FitVector NormalisedFit::MixtureRounds(const FitVector& start, const std::vector<Vector3d>& early,
                                       internal::MixtureState* state, double* log_likelihood) {
  FitVector x = start;
  for (int round = 0; round < o_.robust.rounds; ++round) {
    // The last round on all the points: from a subset's solution alone a switched start's
    // likelihood fell short of its own all-points solution's (one projected bbox20 view 2.26 ->
    // 1.85, its Chamfer 2.26 -> 6.92 mm).
    problem_.points = round == o_.robust.rounds - 1 ? &n_.q : &early;
    const std::vector<Vector3d>& q = *problem_.points;
    internal::MixtureEStep(q, x, state);
    problem_.weights.resize(q.size());
    for (std::size_t i = 0; i < q.size(); ++i) problem_.weights[i] = std::sqrt(state->weights[i]);
    const internal::SolveOutcome s = Solve(x, 1);
    if (s.usable) x = s.x;
  }
  *log_likelihood = internal::MixtureEStep(n_.q, x, state);
  return x;
}

// The EM solution from the best candidate, then candidate switching (EMS): the symmetric
// alternative of the EM solution and the runners-up each get the same EM rounds, and the one whose
// points are likeliest under the mixture wins.
FitVector NormalisedFit::FitMixture(const FitVector& start, const std::vector<Candidate>& ranked, FitResult* result) {
  const FitOptions::Robust& ro = o_.robust;
  const std::vector<Vector3d>& q = n_.q;
  if (!ro.keep_loss) problem_.loss = FitLoss::kNone;
  problem_.max_iterations = ro.iterations;
  problem_.tolerance = ro.tolerance;
  FitVector best = start;
  double best_ll = -std::numeric_limits<double>::infinity();
  auto try_start = [&](const FitVector& from, const std::vector<Vector3d>& early) {
    internal::MixtureState state;
    double ll = 0.0;
    const FitVector x = MixtureRounds(from, early, &state, &ll);
    if (ll > best_ll) {
      best_ll = ll;
      best = x;
      mixture_ = state;
    }
    return x;
  };
  const FitVector first = try_start(start, q);
  if (o_.candidates.restarts && o_.exponents.prior != FitPrior::kSphere) {
    std::vector<FitVector> alternatives;
    if (const auto turned = TurnedCandidate(first)) alternatives.push_back(*turned);
    for (std::size_t i = 1; i < ranked.size() && i <= static_cast<std::size_t>(ro.switch_candidates); ++i)
      alternatives.push_back(ranked[i].outcome.x);
    // The alternatives' rounds but the last on a random subset (FitOptions::robust.switch_points);
    // every start's likelihood and the winner's weights on all the points.
    std::vector<Vector3d> q_switch;
    if (ro.switch_points > 0 && ro.switch_points < q.size())
      for (std::size_t i : RandomSubset(q.size(), ro.switch_points, o_.sampling.seed + 2)) q_switch.push_back(q[i]);
    for (const FitVector& a : alternatives) try_start(a, q_switch.empty() ? q : q_switch);
  }
  problem_.points = &q;
  result->outlier_model = "mixture";
  result->mixture_log_likelihood = best_ll;
  double sum_z = 0.0;
  std::size_t above_half = 0;
  for (double z : mixture_.weights) {
    sum_z += z;
    if (z > 0.5) ++above_half;
  }
  result->inlier_weight_share = sum_z / static_cast<double>(q.size());
  result->inlier_weight_count = above_half;
  result->mixture_sigma = mixture_.sigma * n_.scale;
  result->mixture_outlier_share = mixture_.outlier_share;
  problem_.weights.resize(q.size());
  for (std::size_t i = 0; i < q.size(); ++i) problem_.weights[i] = std::sqrt(mixture_.weights[i]);
  return best;
}

void NormalisedFit::SetSizePrior(const FitVector& best, const internal::MixtureState& mixture) {
  const double weight = coverage_ != nullptr ? 0.0 : o_.size_prior.weight;
  if (weight > 0.0 && o_.robust.enabled) {
    problem_.size_penalty = weight * mixture.sigma * mixture.sigma;
  } else if (weight > 0.0) {
    const std::vector<Vector3d>& q = n_.q;
    std::vector<double> distance(q.size());
    const FitFrame frame(best);
    for (std::size_t i = 0; i < q.size(); ++i)
      distance[i] = std::abs(FitResidual(FitCost::kRadial, frame, q[i], nullptr));
    const double sigma = 1.4826 * Quantile(distance, 0.5);
    problem_.size_penalty = weight * sigma * sigma;
  }
}

internal::SolveOutcome NormalisedFit::SolveFinal(const CandidateRanking& candidates, FitResult* result) {
  problem_.points = &n_.q;
  // The two-sided plane penalty in the final solve only: on the candidates' crude starts it pulls
  // them into worse basins (two ray-cast table-top views, fit_coverage_test.cpp).
  problem_.plane_touch = problem_.plane.has_value() && o_.support.touch;
  problem_.coverage = coverage_.get();
  FitVector best = candidates.best;
  if (o_.robust.enabled) best = FitMixture(best, candidates.ranked, result);
  SetSizePrior(best, mixture_);
  problem_.max_iterations = o_.solve.max_iterations;
  problem_.tolerance = o_.solve.tolerance;
  internal::SolveOutcome final_solve = Solve(best, o_.solve.euclidean_rounds);
  final_solve = TryAlternatives(final_solve, result);
  result->point_evaluations = problem_.point_evaluations;
  return final_solve;
}

internal::SolveOutcome NormalisedFit::TryAlternatives(internal::SolveOutcome final_solve, FitResult* result) {
  const int rounds = o_.solve.euclidean_rounds;
  // The diamond (FitOptions::candidates.diamond_epsilon2): a final e2 near 2 gets the final solve
  // from its 45 degree turned alternative too, and the cheaper wins.
  const double diamond = o_.candidates.diamond_epsilon2;
  if (final_solve.usable && o_.candidates.restarts && o_.exponents.prior != FitPrior::kSphere && diamond < 2.0 &&
      final_solve.x[kFitEpsilon + 1] > diamond) {
    if (const auto turned = TurnedCandidate(final_solve.x)) {
      const internal::SolveOutcome alternative = Solve(*turned, rounds);
      result->diamond_solved = true;
      if (alternative.usable && alternative.cost < (1.0 - 1e-6) * final_solve.cost) final_solve = alternative;
    }
  }
  if (final_solve.usable && o_.solve.clamp_factor > 0.0) {
    if (const auto clamped = ClampedToData(final_solve.x, n_.q, o_.solve.clamp_factor)) {
      const internal::SolveOutcome alternative = Solve(*clamped, rounds);
      if (alternative.usable && alternative.cost < final_solve.cost) final_solve = alternative;
    }
  }
  if (final_solve.usable) final_solve = FreeDepthIfEvident(final_solve);
  return final_solve;
}

// The hidden-depth bound is a prior for what the view does not show; where the points do show a
// deeper body (an end-on cylinder's rim and side wall, a tall object seen from above), the fit with
// the depth freed explains them clearly better and wins: tried when the bound holds the centre at
// its floor, kept when it lowers the evidence cost (EvidenceCosts: the points' distances, plus
// coverage) by more than kDepthEvidence. In distance, not in the fit's fe1 residual: the fe1
// residual of noise n on a face across axis 3 is about 2 n sqrt(a1 a2 / a3), so a body grown away
// from the camera halves the fe1 cost of any noisy face seen head-on with its points no nearer
// (tuning generator plate, noise2, camera not given: a 5 mm disc freed to 181 mm deep, max Chamfer
// 44.99 mm, fit_generators_bench generators=plate conditions=noise2 verbose=1).
// The report seeds' end-on cylinder_3 (60 x 30 x 90 mm, clean, camera given): 11.1 mm of Chamfer
// held at 51.5 mm deep, 0.39 mm freed (fit_accuracy_bench seeds=report only=cylinder_3). The
// candidates keep the bound: solved without it, the real find-superquadric cylinder ran away to
// a 166 mm semi-axis (sq_fit_tool_test.cpp).
internal::SolveOutcome NormalisedFit::FreeDepthIfEvident(const internal::SolveOutcome& bounded) {
  const double g = problem_.depth_direction.dot(bounded.x.segment<3>(kFitCenter)) - problem_.depth_floor;
  if (!(problem_.depth_weight > 0.0)) return bounded;
  if (g > 1e-3) return bounded;  // the centre clear of the floor (at it, the solves end within 1e-4)
  const double weight = problem_.depth_weight;
  problem_.depth_weight = 0.0;
  internal::SolveOutcome free = Solve(bounded.x, o_.solve.euclidean_rounds);
  if (problem_.coverage != nullptr) coverage_->Refresh(bounded.x);
  // Points off both models (outliers, 3 loss scales or more from either surface) witness neither
  // depth: their loss, a pedestal that 10 % outliers make larger than the surface's own, is left out.
  double data_bounded = 0.0, data_free = 0.0;
  if (free.usable) EvidenceCosts(bounded.x, free.x, &data_bounded, &data_free);
  const double evidence_bounded = data_bounded + CoverageCost(bounded.x), evidence_free = data_free + CoverageCost(free.x);
  const bool evident = free.usable && evidence_free < (1.0 - kDepthEvidence) * evidence_bounded;
  // The visible samples are frozen within a solve: a body that grew far behind the bounded one
  // sees surface the samples of the bounded one did not, so the freed solve is repeated from it
  // while that halves the cost again (kFreedRepeatGain, at most twice more).
  for (int k = 0; evident && k < 2; ++k) {
    const internal::SolveOutcome next = Solve(free.x, o_.solve.euclidean_rounds);
    if (!(next.usable && next.cost < (1.0 - kFreedRepeatGain) * free.cost)) break;
    free = next;
  }
  problem_.depth_weight = weight;
  return evident ? free : bounded;
}

void NormalisedFit::EvidenceCosts(const FitVector& a, const FitVector& b, double* cost_a, double* cost_b) const {
  const std::vector<Vector3d>& q = *problem_.points;
  const FitFrame frame_a(a), frame_b(b);
  const std::vector<double> cos_a = internal::EuclideanWeights(q, a), cos_b = internal::EuclideanWeights(q, b);
  const double threshold = 3.0 * problem_.loss_scale;
  double sum_a = 0.0, sum_b = 0.0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    const double w = problem_.weights.empty() ? 1.0 : problem_.weights[i];
    const double ra = w * cos_a[i] * FitResidual(FitCost::kRadial, frame_a, q[i], nullptr);
    const double rb = w * cos_b[i] * FitResidual(FitCost::kRadial, frame_b, q[i], nullptr);
    if (std::abs(ra) >= threshold && std::abs(rb) >= threshold) continue;
    sum_a += RobustLoss(problem_.loss, problem_.loss_scale, ra);
    sum_b += RobustLoss(problem_.loss, problem_.loss_scale, rb);
  }
  problem_.point_evaluations += 4 * q.size();  // two residuals and two normals a point
  *cost_a = sum_a / static_cast<double>(q.size());
  *cost_b = sum_b / static_cast<double>(q.size());
}

double NormalisedFit::CoverageCost(const FitVector& x) const {
  return problem_.coverage != nullptr ? coverage_->Evaluate(FitFrame(x), 0, nullptr, nullptr) : 0.0;
}

// The camera of the fit in the normalised frame, q = A^T (p - c0) / s: the given one, else the
// suggested one when it lies on the estimated side, else the estimate (FitOptions::coverage);
// sets result->viewpoint (cloud frame) and result->viewpoint_source.
std::optional<Vector3d> CameraInNormalisedFrame(const FitOptions& o, const NormalisedPoints& n, FitResult* result) {
  const PrincipalAxes& pa = n.frame;
  auto to_normalised = [&](const Vector3d& p) -> Vector3d { return pa.axes.transpose() * (p - pa.centroid) / n.scale; };
  std::optional<Vector3d> camera;
  if (o.coverage.viewpoint.has_value()) {
    camera = to_normalised(*o.coverage.viewpoint);
    result->viewpoint_source = "given";
  } else if (o.coverage.estimate) {
    const internal::ViewEstimate view = internal::EstimateViewDirection(n.q_init);
    camera = view.direction * kEstimatedCameraDistance;
    result->viewpoint_source = "estimated";
    if (o.coverage.suggested_viewpoint.has_value()) {
      const Vector3d suggested = to_normalised(*o.coverage.suggested_viewpoint);
      if (suggested.norm() > 0.0 && suggested.normalized().dot(view.direction) > 0.5) {
        camera = suggested;
        result->viewpoint_source = "suggested";
      }
    }
  }
  if (camera.has_value()) result->viewpoint = pa.centroid + pa.axes * (*camera * n.scale);
  return camera;
}

// Step 5: the normalised solution x back in the cloud's frame and units, p = c0 + A (s q).
Superquadric InCloudFrame(const FitVector& x, const NormalisedPoints& n) {
  const Superquadric normalised = SuperquadricFromFitVector(x);
  Superquadric out;
  out.size = normalised.size * n.scale;
  out.epsilon = normalised.epsilon;
  out.center = n.frame.centroid + n.frame.axes * (normalised.center * n.scale);
  out.rotation = NearestRotation(n.frame.axes * normalised.rotation);
  return out;
}

// The RMS radial distance and the inlier share of the points as given.
void MeasureDistances(const FitPoints& points, const FitOptions& o, FitResult* result) {
  const Superquadric& out = result->superquadric;
  double sum2 = 0.0;
  std::size_t inliers = 0;
  const double inlier_threshold = 3.0 * o.loss.scale * result->scale_m;
  for (const Vector3d& p : points.given.empty() ? points.used : points.given) {
    const double d = RadialDistance(out.size, out.epsilon, out.ObjectFromWorld(p));
    sum2 += d * d;
    if (d <= inlier_threshold) ++inliers;
  }
  result->rms_distance = std::sqrt(sum2 / points.used.size());
  result->inlier_share = static_cast<double>(inliers) / points.used.size();
}

}  // namespace

Expected<FitResult> FitSuperquadric(const PointCloud& cloud, const FitOptions& o) {
  const auto t_start = std::chrono::steady_clock::now();
  SQ_RETURN_IF_ERROR(ValidateFitOptions(o));
  SQ_RETURN_IF_ERROR(ValidateFitCloud(cloud.points));

  FitResult result;
  result.solver = o.solve.solver;
  result.outlier_model = FitLossName(o.loss.kind);
  result.cost_form = o.solve.cost;
  result.points_in = cloud.size();

  const FitPoints points = SelectPoints(cloud, o, &result);
  const Expected<NormalisedPoints> normalised = Normalise(points);
  if (!normalised.ok()) return normalised.status();
  result.scale_m = normalised->scale;
  const std::optional<Vector3d> camera = CameraInNormalisedFrame(o, *normalised, &result);
  NormalisedFit fit(o, *normalised, camera);
  const CandidateRanking candidates = fit.RankCandidates(&result);
  const internal::SolveOutcome final_solve = fit.SolveFinal(candidates, &result);
  result.status = final_solve.status;
  result.converged = final_solve.converged;
  result.iterations = final_solve.iterations;
  result.cost = final_solve.cost;
  if (!final_solve.usable)
    return SolverFailure("the " + std::string(FitSolverName(o.solve.solver)) + " solve failed (" + final_solve.status +
                         ")");

  result.superquadric = InCloudFrame(final_solve.x, *normalised);
  const Status valid = ValidateSuperquadric(result.superquadric);
  if (!valid.ok()) return SolverFailure("the solve gave no valid superquadric: " + valid.message());
  MeasureDistances(points, o, &result);
  if (o.support.plane.has_value())
    result.lowest_point_height = LowestPointHeight(result.superquadric, *o.support.plane);
  result.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_start).count();
  return result;
}

nlohmann::json FitResult::ToJson() const {
  nlohmann::json fit = {
      {"solver", FitSolverName(solver)},
      {"status", status},
      {"converged", converged},
      {"cost_form", FitCostName(cost_form)},
      {"cost", cost},
      {"iterations", iterations},
      {"time_ms", time_ms},
      {"points_in", points_in},
      {"points_used", points_used},
      {"sparse_dropped", sparse_dropped},
      {"noise_sigma_m", noise_sigma},
      {"denoised", denoised},
      {"diamond_solved", diamond_solved},
      {"restarts", restarts},
      {"best_candidate", best_candidate},
      {"scale_m", scale_m},
      {"rms_distance_m", rms_distance},
      {"inlier_share", inlier_share},
      {"outlier_model", outlier_model},
  };
  if (viewpoint.has_value()) {
    fit["viewpoint"] = {viewpoint->x(), viewpoint->y(), viewpoint->z()};
    fit["viewpoint_source"] = viewpoint_source;
  }
  if (outlier_model == "mixture") {
    fit["inlier_weight_share"] = inlier_weight_share;
    fit["inlier_weight_count"] = inlier_weight_count;
    fit["mixture_sigma_m"] = mixture_sigma;
    fit["mixture_outlier_share"] = mixture_outlier_share;
    fit["mixture_log_likelihood"] = mixture_log_likelihood;
  }
  if (std::isfinite(lowest_point_height)) fit["lowest_point_height_m"] = lowest_point_height;
  return {{"superquadric", SuperquadricToJson(superquadric)}, {"fit", fit}};
}

}  // namespace sq
