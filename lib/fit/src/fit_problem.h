// Private to the fit module: the normalised problem the solvers see, and the two solvers.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sq/core/plane.h"
#include "sq/fit/fit.h"
#include "sq/fit/fit_cost.h"

namespace sq::internal {

class CoverageTerm;  // fit_coverage.h
using FitJacobian = Eigen::Matrix<double, Eigen::Dynamic, kFitParameterCount, Eigen::RowMajor>;

// Minimise (1/N) sum_i rho(r_i(x)^2) over points q_i in the normalised frame, lower <= x <= upper.
struct FitProblem {
  const std::vector<Vector3d>* points = nullptr;
  FitCost cost = FitCost::kRadial;
  FitLoss loss = FitLoss::kCauchy;
  double loss_scale = 0.02;  // normalised units
  FitVector lower, upper, start;
  int max_iterations = 200;
  double tolerance = 1e-7;
  FitHessian hessian = FitHessian::kGaussNewton;  // Ipopt only
  double size_penalty = 0.0;  // lambda: one extra residual sqrt(lambda) (a1 + a2 + a3) / 3
  // Per-point factors on the raw residuals (the cosines of FitCost::kEuclidean); empty = 1.
  std::vector<double> weights;
  // The support plane in the normalised frame, and the weight mu of its one-sided penalty: one
  // extra residual sqrt(mu) min(0, g(x)), g the height of the lowest point above the plane
  // (sq/fit/fit_support.h); zero when there is no plane.
  std::optional<Plane> plane;
  double plane_weight = 0.0;
  // The plane's penalty on both sides, sqrt(mu) g: the object stands on the plane and touches it.
  bool plane_touch = false;
  // The hidden-depth bound (FitOptions::solve.depth_bound): unit direction v towards the camera and
  // the least height h0 along it the centre may have; one extra residual sqrt(mu) min(0, v . t - h0)
  // with mu = depth_weight, after the plane's. Zero weight = no bound.
  Vector3d depth_direction = Vector3d::UnitZ();
  double depth_floor = 0.0;
  double depth_weight = 0.0;
  // The visible-coverage term of FitOptions::coverage.viewpoint (fit_coverage.h): one extra residual per
  // active sample after the plane's; null = none.
  const CoverageTerm* coverage = nullptr;
  // Levenberg-Marquardt only: hold a variable at its bound when the step points out of the box
  // (the step solved again without it), so that the projected path descends (fit_lm.cpp).
  bool hold_bounds = false;
  // Points evaluated so far (residual and Jacobian of one point = 1), the fit's unit of work.
  mutable std::size_t point_evaluations = 0;
};

// The cosines |n . p / |p|| at x for FitCost::kEuclidean, clamped to [0.1, 1].
std::vector<double> EuclideanWeights(const std::vector<Vector3d>& points, const FitVector& x);

struct SolveOutcome {
  FitVector x;
  double cost = 0.0;  // (1/N) sum rho(r^2) at x
  int iterations = 0;
  bool converged = false;
  bool usable = false;  // x is finite and the solver ended without an error
  std::string status;
};

// FitResidual(FitCost::kFe1, frame, q[i], row i) for the `count` (1 to kFitBatch) points from
// q, kFitBatch at a time with vectorised log and exp (fit_batch.cpp); `jacobian` may be null.
constexpr int kFitBatch = 16;
// Column-major: each column is one kFitBatch array, so that the batch's formulas are vectorised
// (into a row-major block they were strided scalar stores, callgrind).
using FitBatchJacobian = Eigen::Matrix<double, kFitBatch, kFitParameterCount, Eigen::ColMajor>;
void Fe1ResidualBatch(const FitFrame& frame, const Vector3d* q, int count, double* residuals,
                      FitBatchJacobian* jacobian);
// RobustifyResidual(FitLoss::kCauchy, scale, ...) on the `count` residuals and rows, vectorised.
void CauchyBatch(double scale, int count, double* residuals, FitBatchJacobian* jacobian);

// Rows of the residual vector: the points, the size prior, the plane, the depth bound, the coverage
// samples.
Eigen::Index FitResidualCount(const FitProblem& problem);

// The objective at x; fills the robustified residuals r~_i / sqrt(N) (so that their squared sum
// is the objective), plus the size-prior residual and the support-plane residual as the last rows, and their Jacobian when asked.
double EvaluateFit(const FitProblem& problem, const FitVector& x, Eigen::VectorXd* residuals,
                   FitJacobian* jacobian);

// Points whose distance to their k-th nearest neighbour exceeds `factor` x the median of that
// distance (k >= 1; none marked when there are too few points).
std::vector<bool> SparsePoints(const std::vector<Vector3d>& points, int k, double factor);
// SparsePoints, and the points of every connected component with less than `min_share` of the
// points when each point is linked to its k nearest neighbours within the same threshold
// (fit_components.cpp; min_share 0 = SparsePoints alone).
std::vector<bool> OutlierPoints(const std::vector<Vector3d>& points, int k, double factor, double min_share);
// The points SparsePoints does not mark, in their order.
std::vector<Vector3d> DenseCore(const std::vector<Vector3d>& points, int k, double factor);

// Moving-least-squares denoising (fit_denoise.cpp): every point moved onto the quadric height
// field fitted to its k nearest neighbours, when the noise measured by leave-one-out local fits
// exceeds `min_noise_ratio` x the median nearest-neighbour spacing (`points` empty otherwise).
struct DenoisedPoints {
  std::vector<Vector3d> points;  // the moved points, in the input's order, when `applied`
  double noise_sigma = 0.0;  // 1.4826 x the median distance of a point to its neighbours' quadric
  double spacing = 0.0;      // median distance of a point to its nearest neighbour
  bool applied = false;      // the points were moved
};
DenoisedPoints DenoisePoints(const std::vector<Vector3d>& points, int k, double min_noise_ratio);

// The viewing side of a single view from its points (fit_viewpoint.cpp), `q` centred in their
// principal frame (z the axis of least spread): the unit direction from the points towards the
// sensor, and the height field's curvature a + c whose sign chose the side (near 0: a guess).
// `margin`: the 10 % quantile of n_i . direction over the outward normals.
struct ViewEstimate {
  Vector3d direction = Vector3d::UnitZ();
  double curvature = 0.0;
  double margin = 1.0;
};
ViewEstimate EstimateViewDirection(const std::vector<Vector3d>& q);

SolveOutcome SolveWithIpopt(const FitProblem& problem);
SolveOutcome SolveWithCeres(const FitProblem& problem);
// The same trust region as SolveWithCeres without Ceres (fit_lm.cpp, FitSolver::kLm).
SolveOutcome SolveWithLevenbergMarquardt(const FitProblem& problem);

}  // namespace sq::internal
