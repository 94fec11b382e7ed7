// Options, validation, normalisation, initial guesses, restarts and the result of the fit; the
// solvers are in fit_ipopt.cpp and fit_ceres.cpp, the residuals in fit_cost.cpp.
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
const char* FitSolverName(FitSolver s) { return s == FitSolver::kIpopt ? "ipopt" : "ceres"; }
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
  static const FitSolver v[] = {FitSolver::kIpopt, FitSolver::kCeres};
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
  if (!(o.denoise.neighbours == 0 || o.denoise.neighbours >= 6))
    return InvalidArgument("denoise.neighbours: expected 0 (off) or >= 6");
  if (!(o.denoise.min_noise >= 0.0)) return InvalidArgument("denoise.min_noise: expected >= 0");
  if (!(candidates.tie >= 0.0)) return InvalidArgument("candidates.tie: expected >= 0");
  if (!(o.size_prior.weight >= 0.0)) return InvalidArgument("size_prior.weight: expected >= 0");
  if (solve.euclidean_rounds < 1) return InvalidArgument("solve.euclidean_rounds: expected >= 1");
  if (candidates.iterations < 1) return InvalidArgument("candidates.iterations: expected >= 1");
  if (candidates.screen_iterations < 0) return InvalidArgument("candidates.screen_iterations: expected >= 0");
  if (candidates.keep < 1) return InvalidArgument("candidates.keep: expected >= 1");
  if (!(candidates.tolerance > 0.0)) return InvalidArgument("candidates.tolerance: expected > 0");
  if (robust.enabled && solve.cost == FitCost::kEuclidean)
    return InvalidArgument("robust.enabled: not available with the euclidean cost (both weight the residuals)");
  if (robust.rounds < 1) return InvalidArgument("robust.rounds: expected >= 1");
  if (robust.iterations < 1) return InvalidArgument("robust.iterations: expected >= 1");
  if (!(robust.tolerance > 0.0)) return InvalidArgument("robust.tolerance: expected > 0");
  if (robust.core_neighbours < 1) return InvalidArgument("robust.core_neighbours: expected >= 1");
  if (!(robust.core_factor == 0.0 || robust.core_factor > 1.0))
    return InvalidArgument("robust.core_factor: expected 0 (off) or > 1");
  if (!(robust.core_min_share >= 0.0 && robust.core_min_share < 1.0))
    return InvalidArgument("robust.core_min_share: expected a value in [0, 1)");
  if (solve.max_iterations < 1) return InvalidArgument("solve.max_iterations: expected >= 1");
  if (!(solve.tolerance > 0.0)) return InvalidArgument("solve.tolerance: expected > 0");
  if (!(solve.noise_tolerance >= 0.0)) return InvalidArgument("solve.noise_tolerance: expected >= 0");
  if (!(o.support.weight > 0.0)) return InvalidArgument("support.weight: expected > 0");
  if (o.support.plane.has_value() && !(o.support.plane->normal.allFinite() && std::isfinite(o.support.plane->offset) &&
                                       std::abs(o.support.plane->normal.norm() - 1.0) < 1e-6))
    return InvalidArgument("support.plane: expected a unit normal and a finite offset");
  if (coverage.viewpoint.has_value() && !coverage.viewpoint->allFinite())
    return InvalidArgument("coverage.viewpoint: expected a finite point");
  if (!(o.size_prior.viewpoint_weight >= 0.0)) return InvalidArgument("size_prior.viewpoint_weight: expected >= 0");
  if (!(coverage.weight > 0.0)) return InvalidArgument("coverage.weight: expected > 0");
  if (!(solve.clamp_factor == 0.0 || solve.clamp_factor > 1.0))
    return InvalidArgument("solve.clamp_factor: expected 0 or > 1");
  if (coverage.samples < 1 || coverage.samples > 32) return InvalidArgument("coverage.samples: expected 1 to 32");
  if (!(coverage.dead_zone >= 0.0)) return InvalidArgument("coverage.dead_zone: expected >= 0");
  if (!(coverage.cap > 0.0 && coverage.cap <= 1.0)) return InvalidArgument("coverage.cap: expected a value in (0, 1]");
  return Status::Ok();
}

namespace {

struct PrincipalAxes {
  Vector3d centroid;
  Matrix3d axes;         // columns: principal directions, decreasing variance, det +1
  Vector3d std_dev;      // along those axes, decreasing
};

PrincipalAxes ComputePrincipalAxes(const std::vector<Vector3d>& points) {
  PrincipalAxes pa;
  pa.centroid = Vector3d::Zero();
  for (const Vector3d& p : points) pa.centroid += p;
  pa.centroid /= static_cast<double>(points.size());
  Matrix3d cov = Matrix3d::Zero();
  for (const Vector3d& p : points) {
    const Vector3d d = p - pa.centroid;
    cov += d * d.transpose();
  }
  cov /= static_cast<double>(points.size());
  Eigen::SelfAdjointEigenSolver<Matrix3d> eig(cov);  // ascending eigenvalues
  for (int k = 0; k < 3; ++k) {
    Vector3d v = eig.eigenvectors().col(2 - k);
    // A sign that turns with the cloud (so the start, and the result, do not depend on the
    // frame): the third moment along the axis positive.
    double skew = 0.0;
    for (const Vector3d& p : points) {
      const double t = v.dot(p - pa.centroid);
      skew += t * t * t;
    }
    if (skew < 0.0) v = -v;
    pa.axes.col(k) = v;
    pa.std_dev[k] = std::sqrt(std::max(0.0, eig.eigenvalues()[2 - k]));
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
  std::vector<std::size_t> idx(n);
  std::iota(idx.begin(), idx.end(), 0);
  if (count >= n) return idx;
  std::mt19937_64 rng(seed);
  for (std::size_t i = 0; i < count; ++i) {  // partial Fisher-Yates
    std::uniform_int_distribution<std::size_t> pick(i, n - 1);
    std::swap(idx[i], idx[pick(rng)]);
  }
  idx.resize(count);
  std::sort(idx.begin(), idx.end());
  return idx;
}

void EpsilonBounds(const FitOptions& o, Eigen::Vector2d* lo, Eigen::Vector2d* hi) {
  switch (o.exponents.prior) {
    case FitPrior::kNone:
      *lo << o.exponents.min, o.exponents.min;
      *hi << o.exponents.max, o.exponents.max;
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
  for (const Vector3d& p : points)
    if (!p.allFinite()) return InvalidInput("non-finite point");
  const PrincipalAxes pa = ComputePrincipalAxes(points);
  // Degenerate geometry from the spread along the principal axes, relative to the largest one.
  const double magnitude = std::max(pa.centroid.cwiseAbs().maxCoeff(), 1e-300);
  if (pa.std_dev[0] == 0.0 || pa.std_dev[0] < 1e-12 * magnitude)
    return InvalidInput("all " + std::to_string(points.size()) + " points are equal");
  if (pa.std_dev[1] < 1e-6 * pa.std_dev[0]) return InvalidInput("the points are collinear");
  if (pa.std_dev[2] < 1e-4 * pa.std_dev[0])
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
  result.viewpoint = o.coverage.viewpoint;

  // 1. Deterministic subsets: the points of the final solve, and the smaller candidate set.
  const std::size_t n_use = o.sampling.max_points == 0 ? cloud.size() : std::min(o.sampling.max_points, cloud.size());
  std::vector<Vector3d> used;
  used.reserve(n_use);
  for (std::size_t i : RandomSubset(cloud.size(), n_use, o.sampling.seed)) used.push_back(cloud.points[i]);
  if (o.sparse.neighbours > 0) {
    const std::vector<bool> sparse = internal::SparsePoints(used, o.sparse.neighbours, o.sparse.factor);
    std::vector<Vector3d> dense;
    dense.reserve(used.size());
    for (std::size_t i = 0; i < used.size(); ++i)
      if (!sparse[i]) dense.push_back(used[i]);
    // Keep everything when rejection would leave too little to fit (or a degenerate remainder).
    if (dense.size() >= 11 && ValidateFitCloud(dense).ok()) {
      result.sparse_dropped = used.size() - dense.size();
      used = std::move(dense);
    }
  }
  result.points_used = used.size();
  // Denoising (FitOptions::denoise): the solves see the moved points; `given` keeps
  // the points as given for the reported distances (empty when nothing was moved).
  std::vector<Vector3d> given;
  if (o.denoise.neighbours > 0 && !o.robust.enabled) {
    internal::DenoisedPoints denoised = internal::DenoisePoints(used, o.denoise.neighbours, o.denoise.min_noise);
    result.noise_sigma = denoised.noise_sigma;
    result.denoised = denoised.applied;
    if (denoised.applied) {
      given = std::move(used);
      used = std::move(denoised.points);
    }
  }

  // With the outlier model, the initial frame, extents and candidates come from the dense core
  // (FitOptions::robust.core_factor); the mixture then weighs all the used points.
  std::vector<Vector3d> core;
  if (o.robust.enabled && o.robust.core_factor > 0.0) {
    core = internal::DenseCore(used, o.robust.core_neighbours, o.robust.core_factor);
    if (core.size() < 11 || !ValidateFitCloud(core).ok() ||
        static_cast<double>(used.size() - core.size()) < o.robust.core_min_share * static_cast<double>(used.size()))
      core.clear();
  }
  const std::vector<Vector3d>& init = core.empty() ? used : core;

  // 2. Normalisation: principal frame, and the scale s = largest robust half-extent.
  const PrincipalAxes pa = ComputePrincipalAxes(init);
  std::vector<Vector3d> q(used.size()), q_init(init.size());
  for (std::size_t i = 0; i < used.size(); ++i) q[i] = pa.axes.transpose() * (used[i] - pa.centroid);
  for (std::size_t i = 0; i < init.size(); ++i) q_init[i] = pa.axes.transpose() * (init[i] - pa.centroid);
  Vector3d half, mid;
  QuantileExtents(q_init, Matrix3d::Identity(), Vector3d::Zero(), &half, &mid);
  const double scale = half.maxCoeff();
  if (!(scale > 0.0)) return InvalidInput("the points have no extent");
  result.scale_m = scale;
  for (Vector3d& p : q) p /= scale;
  for (Vector3d& p : q_init) p /= scale;
  half /= scale;
  mid /= scale;

  internal::FitProblem problem;
  problem.cost = o.solve.cost;
  problem.loss = o.loss.kind;
  problem.loss_scale = o.loss.scale;
  problem.max_iterations = o.solve.max_iterations;
  problem.tolerance = o.solve.tolerance;
  problem.hessian = o.solve.ipopt_hessian;
  if (o.support.plane.has_value()) {
    // n . p + d with p = c0 + s A q: n' = A^T n, d' = (n . c0 + d) / s.
    const Plane& plane = *o.support.plane;
    problem.plane = Plane{pa.axes.transpose() * plane.normal, (plane.SignedDistance(pa.centroid)) / scale};
    problem.plane_weight = o.support.weight;
  }
  // The visible-coverage term (fit_coverage.h) over all the used points. The candidates are solved
  // without it (from the crude starts, frozen visible samples led them into worse basins: README)
  // but ranked with it; the final solve has it.
  std::unique_ptr<internal::CoverageTerm> coverage;
  if (o.coverage.viewpoint.has_value())
    coverage = std::make_unique<internal::CoverageTerm>(
        q, pa.axes.transpose() * (*o.coverage.viewpoint - pa.centroid) / scale, o.coverage.samples,
        o.coverage.dead_zone, o.coverage.cap, o.coverage.weight);
  Eigen::Vector2d eps_lo = Eigen::Vector2d::Zero(), eps_hi = Eigen::Vector2d::Zero();
  EpsilonBounds(o, &eps_lo, &eps_hi);
  // Bounds (method.md section 2): sizes up to 2x the largest half-extent, the centre within 2x of
  // it around the initial centre; rotation vectors are free within +-2 pi.
  problem.lower << Vector3d::Constant(1e-3), eps_lo, mid - Vector3d::Constant(2.0), Vector3d::Constant(-2 * M_PI);
  problem.upper << Vector3d::Constant(2.0), eps_hi, mid + Vector3d::Constant(2.0), Vector3d::Constant(2 * M_PI);
  const Eigen::Vector2d eps_start =
      Eigen::Vector2d(o.candidates.start_epsilon1, o.candidates.start_epsilon2).cwiseMax(eps_lo).cwiseMin(eps_hi);
  // Partial views see only a shell: a zero extent along the view direction is no size guess.
  const Vector3d size_start = half.cwiseMax(Vector3d::Constant(0.1)).cwiseMin(Vector3d::Constant(1.0));

  auto solve = [&](const FitVector& start, int rounds) {
    problem.start = start.cwiseMax(problem.lower).cwiseMin(problem.upper);
    internal::SolveOutcome s;
    int iterations = 0;
    for (int round = 0; round < (o.solve.cost == FitCost::kEuclidean ? rounds : 1); ++round) {
      if (o.solve.cost == FitCost::kEuclidean)
        problem.weights = internal::EuclideanWeights(*problem.points, problem.start);
      if (problem.coverage != nullptr) coverage->Refresh(problem.start);
      s = o.solve.solver == FitSolver::kIpopt ? internal::SolveWithIpopt(problem) : internal::SolveWithCeres(problem);
      iterations += s.iterations;
      if (!s.usable) break;
      problem.start = s.x;
    }
    s.iterations = iterations;
    return s;
  };
  auto start_for_axis = [&](int k) {
    FitVector x;
    Vector3d size;
    for (int c = 0; c < 3; ++c) size[c] = size_start[(k + 1 + c) % 3];
    x << size, eps_start, mid, PermutationRotationVector(k);
    return x;
  };

  // 3. Candidates on a small subset: each principal axis as the object's z; then, when the two
  // other sizes are within a ratio 0.6-1.4 (EMS), the same fit turned 45 degrees about z with
  // e2 -> 2 - e2 and the x-y sizes set to the 45 degree radius 2^((1 - e2) / 2) a.
  FitVector best = start_for_axis(0);
  struct Candidate {
    internal::SolveOutcome outcome;
    int index = 0;
  };
  std::vector<Candidate> candidates;
  const auto by_cost = [](const Candidate& a, const Candidate& b) { return a.outcome.cost < b.outcome.cost; };
  if (o.candidates.restarts) {
    std::vector<Vector3d> q_small;
    for (std::size_t i : RandomSubset(q_init.size(), std::min(o.candidates.points, q_init.size()), o.sampling.seed + 1))
      q_small.push_back(q_init[i]);
    problem.points = &q_small;
    problem.max_iterations = o.candidates.iterations;
    problem.tolerance = o.candidates.tolerance;
    // Each candidate first gets `screen` iterations; only the `keep` cheapest then continue to
    // `candidate_iterations` (successive halving: a basin that is clearly worse after a few
    // steps rarely wins, and most of the candidates' time went into converging losers).
    const int screen = o.candidates.screen_iterations;
    const int keep = o.candidates.keep;
    problem.max_iterations = screen > 0 ? screen : o.candidates.iterations;
    auto consider = [&](const FitVector& start) {
      Candidate c{solve(start, 1), result.restarts++};
      if (c.outcome.usable) candidates.push_back(c);
      return c.outcome;
    };
    for (int k = 0; k < 3; ++k) {
      const internal::SolveOutcome s = consider(start_for_axis(k));
      if (!s.usable || o.exponents.prior == FitPrior::kSphere) continue;
      if (const auto turned = TurnedCandidate(s.x)) consider(*turned);
    }
    // Stable order by cost (ties by index) so that the choice is deterministic.
    std::stable_sort(candidates.begin(), candidates.end(),
                     by_cost);
    if (screen > 0 && !candidates.empty()) {
      problem.max_iterations = std::max(1, o.candidates.iterations - screen);
      const std::size_t n_keep = std::min<std::size_t>(std::max(keep, 1), candidates.size());
      for (std::size_t i = 0; i < n_keep; ++i) {
        if (candidates[i].outcome.converged) continue;
        const internal::SolveOutcome s = solve(candidates[i].outcome.x, 1);
        if (s.usable) candidates[i].outcome = s;
      }
      std::stable_sort(candidates.begin(), candidates.begin() + static_cast<std::ptrdiff_t>(n_keep),
                       by_cost);
    }
    // With a viewpoint: rank by data plus coverage, each candidate with its own visible samples.
    if (coverage != nullptr) {
      problem.coverage = coverage.get();
      for (Candidate& c : candidates) {
        coverage->Refresh(c.outcome.x);
        c.outcome.cost = internal::EvaluateFit(problem, c.outcome.x, nullptr, nullptr);
      }
      problem.coverage = nullptr;
      std::stable_sort(candidates.begin(), candidates.end(),
                       by_cost);
    }
    if (!candidates.empty()) {
      best = candidates.front().outcome.x;
      result.best_candidate = candidates.front().index;
    }
  } else {
    result.restarts = 1;
  }

  // 4. The final solve on all the used points.
  problem.points = &q;
  problem.coverage = coverage.get();
  internal::MixtureState mixture;
  if (o.robust.enabled) {
    // The Gaussian-plus-uniform outlier model (fit_mixture.cpp): EM rounds from the best
    // candidate, then candidate switching (EMS): the symmetric alternatives of the EM solution
    // and the runner-up candidate each get the same EM rounds, and the one whose points are
    // likeliest under the mixture wins.
    if (!o.robust.keep_loss) problem.loss = FitLoss::kNone;
    problem.max_iterations = o.robust.iterations;
    problem.tolerance = o.robust.tolerance;
    auto em = [&](const FitVector& start, internal::MixtureState* state, double* log_likelihood) {
      FitVector x = start;
      for (int round = 0; round < o.robust.rounds; ++round) {
        internal::MixtureEStep(q, x, state);
        problem.weights.resize(q.size());
        for (std::size_t i = 0; i < q.size(); ++i) problem.weights[i] = std::sqrt(state->weights[i]);
        const internal::SolveOutcome s = solve(x, 1);
        if (s.usable) x = s.x;
      }
      *log_likelihood = internal::MixtureEStep(q, x, state);
      return x;
    };
    double best_ll = -std::numeric_limits<double>::infinity();
    auto try_start = [&](const FitVector& start) {
      internal::MixtureState state;
      double ll = 0.0;
      const FitVector x = em(start, &state, &ll);
      if (ll > best_ll) {
        best_ll = ll;
        best = x;
        mixture = state;
      }
      return x;
    };
    const FitVector first = try_start(best);
    if (o.candidates.restarts && o.exponents.prior != FitPrior::kSphere) {
      std::vector<FitVector> alternatives;
      if (const auto turned = TurnedCandidate(first)) alternatives.push_back(*turned);
      for (std::size_t i = 1; i < candidates.size() && i <= static_cast<std::size_t>(o.robust.switch_candidates); ++i)
        alternatives.push_back(candidates[i].outcome.x);
      for (const FitVector& a : alternatives) try_start(a);
    }
    result.outlier_model = "mixture";
    result.mixture_log_likelihood = best_ll;
    double sum_z = 0.0;
    std::size_t above_half = 0;
    for (double z : mixture.weights) {
      sum_z += z;
      if (z > 0.5) ++above_half;
    }
    result.inlier_weight_share = sum_z / static_cast<double>(q.size());
    result.inlier_weight_count = above_half;
    result.mixture_sigma = mixture.sigma * scale;
    result.mixture_outlier_share = mixture.outlier_share;
    for (std::size_t i = 0; i < q.size(); ++i) problem.weights[i] = std::sqrt(mixture.weights[i]);
  }
  const double size_penalty = o.coverage.viewpoint.has_value() ? o.size_prior.viewpoint_weight : o.size_prior.weight;
  if (size_penalty > 0.0 && o.robust.enabled) {
    problem.size_penalty = size_penalty * mixture.sigma * mixture.sigma;
  } else if (size_penalty > 0.0) {
    std::vector<double> distance(q.size());
    const FitFrame frame(best);
    for (std::size_t i = 0; i < q.size(); ++i)
      distance[i] = std::abs(FitResidual(FitCost::kRadial, frame, q[i], nullptr));
    const double sigma = 1.4826 * Quantile(distance, 0.5);
    problem.size_penalty = size_penalty * sigma * sigma;
  }
  problem.max_iterations = o.solve.max_iterations;
  problem.tolerance = o.solve.tolerance;
  problem.noise_tolerance = o.robust.enabled ? 0.0 : o.solve.noise_tolerance;  // FitOptions::solve.noise_tolerance
  internal::SolveOutcome final_solve = solve(best, o.solve.euclidean_rounds);
  // FitOptions::candidates.tie: a runner-up within the share gets its own final solve. Not with
  // the outlier model, whose candidate switching already polishes the runner-up.
  if (!o.robust.enabled && o.candidates.tie > 0.0 && candidates.size() > 1 && final_solve.usable &&
      candidates[1].outcome.cost < (1.0 + o.candidates.tie) * candidates[0].outcome.cost) {
    const internal::SolveOutcome alternative = solve(candidates[1].outcome.x, o.solve.euclidean_rounds);
    result.tie_solved = true;
    // The margin keeps the choice stable when both land on the same solid (an axis permutation
    // of it, equal cost to rounding), so that a cloud in millimetres gives the same parameters.
    if (alternative.usable && alternative.cost < (1.0 - 1e-6) * final_solve.cost) {
      final_solve = alternative;
      result.best_candidate = candidates[1].index;
    }
  }
  if (final_solve.usable && o.solve.clamp_factor > 0.0) {
    if (const auto clamped = ClampedToData(final_solve.x, q, o.solve.clamp_factor)) {
      const internal::SolveOutcome alternative = solve(*clamped, o.solve.euclidean_rounds);
      if (alternative.usable && alternative.cost < final_solve.cost) final_solve = alternative;
    }
  }
  result.point_evaluations = problem.point_evaluations;
  result.status = final_solve.status;
  result.converged = final_solve.converged;
  result.iterations = final_solve.iterations;
  result.cost = final_solve.cost;
  if (!final_solve.usable)
    return SolverFailure("the " + std::string(FitSolverName(o.solve.solver)) + " solve failed (" + final_solve.status +
                         ")");

  // 5. Back to the cloud's frame and units: p = R0 (s q) + c0.
  const Superquadric n = SuperquadricFromFitVector(final_solve.x);
  Superquadric& out = result.superquadric;
  out.size = n.size * scale;
  out.epsilon = n.epsilon;
  out.center = pa.centroid + pa.axes * (n.center * scale);
  out.rotation = NearestRotation(pa.axes * n.rotation);
  const Status valid = ValidateSuperquadric(out);
  if (!valid.ok()) return SolverFailure("the solve gave no valid superquadric: " + valid.message());

  double sum2 = 0.0;
  std::size_t inliers = 0;
  const double inlier_threshold = 3.0 * o.loss.scale * scale;
  for (const Vector3d& p : given.empty() ? used : given) {
    const double d = RadialDistance(out.size, out.epsilon, out.ObjectFromWorld(p));
    sum2 += d * d;
    if (d <= inlier_threshold) ++inliers;
  }
  result.rms_distance = std::sqrt(sum2 / used.size());
  result.inlier_share = static_cast<double>(inliers) / used.size();
  if (o.support.plane.has_value()) result.lowest_point_height = LowestPointHeight(out, *o.support.plane);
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
      {"tie_solved", tie_solved},
      {"restarts", restarts},
      {"best_candidate", best_candidate},
      {"scale_m", scale_m},
      {"rms_distance_m", rms_distance},
      {"inlier_share", inlier_share},
      {"outlier_model", outlier_model},
  };
  if (viewpoint.has_value()) fit["viewpoint"] = {viewpoint->x(), viewpoint->y(), viewpoint->z()};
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
