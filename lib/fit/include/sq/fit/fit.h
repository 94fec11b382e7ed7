// Fitting one superquadric to a single-view point cloud (paper Eq. 2, docs/method.md section 2).
//
// FitSuperquadric(cloud, options) -> FitResult. The pipeline:
//   1. validate the cloud (>= 11 points, not all equal, not collinear, not planar: covariance
//      eigenvalues), then draw a deterministic random subset of `max_points` points;
//   2. normalise: centre on the centroid, rotate into the principal axes and divide by a scale
//      (the largest half-extent), so the problem the solver sees does not depend on the cloud's
//      frame or units (the same cloud in millimetres gives the same shape, scaled by 1000);
//   3. build candidate initial guesses (the principal-axis box, its axis permutations, the EMS 45
//      degree rotation with e2 -> 2 - e2), solve each on a small subset, keep the best;
//   4. polish the best candidate on all `max_points` points with Ipopt or Ceres
//      Levenberg-Marquardt, both with exact analytic first derivatives (sq/fit/fit_cost.h);
//   5. map the solution back to the cloud's frame and units and validate it.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "sq/core/cloud.h"
#include "sq/core/plane.h"
#include "sq/core/status.h"
#include "sq/core/superquadric.h"

namespace sq {

// The per-point residual r_i minimised as sum_i rho(r_i^2) (docs/method.md section 2).
enum class FitCost {
  kRadial,  // r = |p| (1 - F^(-e1/2)): the radial distance to the surface along the ray from the centre
  // r = w |p| (1 - F^(-e1/2)), w = |n . p/|p||: the radial distance times the cosine between the ray
  // and the surface normal n, i.e. the first-order Euclidean distance to the surface. w is frozen
  // during a solve and refreshed between solves (fixed-point iteration). The radial distance alone
  // overestimates the distance where the ray meets the surface obliquely, and with noise that
  // favours models whose centre lies far behind the visible surface (too large).
  kEuclidean,
  kEq2,     // r = sqrt(a1 a2 a3) (F - 1): the paper's Eq. 2 as printed
  kFe1,     // r = sqrt(a1 a2 a3) (F^e1 - 1): the reference code's (Solina & Bajcsy's) form
};
enum class FitSolver { kIpopt, kCeres };
// Robust loss rho(s) on s = r^2, with scale c: kNone s; kCauchy c^2 ln(1 + s / c^2);
// kHuber s if s <= c^2 else 2 c sqrt(s) - c^2.
enum class FitLoss { kNone, kCauchy, kHuber };
// Shape priors of the ICRA 2018 follow-up: bounds on the exponents.
enum class FitPrior {
  kNone,      // e1, e2 in [min_epsilon, max_epsilon]
  kBox,       // e1, e2 in [0.05, 0.6]
  kCylinder,  // e1 in [0.05, 0.3], e2 in [0.8, 1.2]
  kSphere,    // e1 = e2 = 1 (held within 1 +- 1e-6)
};
// Ipopt's Hessian: L-BFGS (limited-memory) or the Gauss-Newton matrix 2 J^T J of the residuals.
enum class FitHessian { kLbfgs, kGaussNewton };

const char* FitCostName(FitCost cost);      // "euclidean", "radial", "eq2", "fe1"
const char* FitSolverName(FitSolver solver);  // "ipopt", "ceres"
const char* FitLossName(FitLoss loss);      // "none", "cauchy", "huber"
const char* FitPriorName(FitPrior prior);   // "none", "box", "cylinder", "sphere"
const char* FitHessianName(FitHessian hessian);  // "lbfgs", "gauss-newton"
Expected<FitCost> ParseFitCost(const std::string& name);
Expected<FitSolver> ParseFitSolver(const std::string& name);
Expected<FitLoss> ParseFitLoss(const std::string& name);
Expected<FitPrior> ParseFitPrior(const std::string& name);
Expected<FitHessian> ParseFitHessian(const std::string& name);

struct FitOptions {
  // Ceres by default: as accurate as Ipopt on the same model and several times faster (README).
  FitSolver solver = FitSolver::kCeres;
  // Residual form; fe1 was the most accurate one measured (README, sq-fit).
  FitCost cost = FitCost::kFe1;
  // Solves of the kEuclidean fixed-point iteration: candidates get 1, the final solve this many
  // (>= 1).
  int euclidean_rounds = 3;
  // Robust loss against outliers, and its scale c as a share of the object scale (the largest
  // half-extent of the cloud along its principal axes), so that it does not depend on units.
  // Range (0, 1]. Default 0.02: 1 mm for a 5 cm object.
  FitLoss loss = FitLoss::kCauchy;
  double loss_scale = 0.02;
  // Weight k of a size prior in the final solve: lambda ((a1 + a2 + a3) / 3)^2 with sizes in units
  // of the object scale and lambda = k sigma^2, sigma the robust spread (1.4826 x median absolute
  // radial distance) of the points around the best candidate, in the same units. A partial view
  // constrains the hidden depth only through the curvature of the visible side; with noise the
  // data term is nearly flat along it and the fit drifts to large models. The prior picks the
  // smallest model the data allows, and vanishes on clean data. >= 0; 0 disables it. Default 0.1,
  // a compromise measured (README): without it noisy synthetic views have catastrophic fits
  // (90th percentile 44 mm) and the real milk carton grows to 23 cm semi-axes; at 0.3 the real
  // superquadric-lib bottle shrinks from 176 to 133 mm height.
  double size_penalty = 0.1;
  // Sparse-point rejection before the fit: drop points whose distance to their k-th nearest
  // neighbour exceeds `sparse_factor` x the median of that distance (uniform outliers are far
  // sparser than a sampled surface). k >= 0, 0 disables it; factor > 1.
  int sparse_neighbours = 8;
  double sparse_factor = 3.0;
  // Denoising after the sparse rejection (lib/fit/src/fit_denoise.cpp): every point is moved onto a
  // quadric height field fitted by weighted least squares to its `denoise_neighbours` nearest
  // neighbours (moving least squares), when the noise measured by leave-one-out fits to each
  // point's 12 nearest others (1.4826 x the median residual) exceeds `denoise_min_noise` x the
  // median nearest-neighbour spacing. Every solve then sees the moved points; `rms_distance` and
  // `inlier_share` are still measured on the points as given. Not with `robust`: the mixture
  // models the noise itself, and smoothing first drew 40 % outliers into the surface (median
  // Chamfer 0.68 -> 1.53 mm, tune seeds). Clean views measure at most 0.02 x the spacing, clean
  // boxes with few points and many edges up to 0.18, views with 2 mm noise at 1,000 points
  // 0.6-1.1 (fit_accuracy_bench tune seeds, tests/parts_test.cpp): the default 0.3 leaves clean
  // and outlier views exactly as without it. With 2 mm noise at 1,000 points it takes the median /
  // p90 Chamfer from 2.54 / 5.42 to 1.48 / 2.98 mm (tune seeds; README).
  // k = 30: 16 left more noise (p90 7.9 mm), 40 rounded edges (median 1.8 mm). k = 0 disables
  // it, else k >= 6; min noise >= 0.
  int denoise_neighbours = 30;
  double denoise_min_noise = 0.3;
  // Outlier model (`sq-fit --robust`, issue 8): after the candidates, EM rounds of a
  // Gaussian-plus-uniform mixture on the radial distances (after EMS, Liu et al. CVPR 2022):
  // every point weighted by its posterior probability of lying on the surface, the noise sigma
  // and the outlier share estimated from the data; then candidate switching (the 45 degree
  // symmetric alternative and the runner-up candidate, each refined the same way, the likeliest
  // under the mixture wins). The final solve keeps the last weights (and `loss`, see
  // robust_keep_loss).
  bool robust = false;
  int robust_rounds = 3;       // EM rounds per start (>= 1)
  int robust_iterations = 15;  // iteration limit of each weighted solve (>= 1)
  // Convergence tolerance of each weighted solve (> 0); 1e-4, as the candidates'.
  double robust_tolerance = 1e-4;
  // Runners-up of the candidate stage that also get the EM rounds in candidate switching (>= 0).
  int robust_switch_candidates = 1;
  // Robust initialisation: the principal frame, the extents and the candidates' points come from
  // the dense core, the points whose distance to their k-th nearest neighbour is at most
  // `robust_core_factor` x the median one (the sparse-point test again, stricter), when it drops
  // at least `robust_core_min_share` of the points left by the sparse rejection. That rejection
  // keeps about 28 % outliers in a view with 40 % (a uniform cloud around a small object is not
  // much sparser than its surface): their centroid and covariance pull the principal frame and
  // the extents, and every candidate starts in a wrong basin although the true shape is far
  // likelier under the mixture. The core at 1.5 keeps about 6 % and drops 0.3 % of the surface
  // points (tune seeds). It drops 1-5 % of clean or noisy views and 4-8 % with 10-20 % outliers
  // but 16-30 % with 40 %: below the share the start is the old one, which the core made worse
  // on one clean view (README). k >= 1; factor 0 (off) or > 1; share in [0, 1).
  int robust_core_neighbours = 8;
  double robust_core_factor = 1.5;
  double robust_core_min_share = 0.1;
  // Keep the robust loss `loss` in the weighted solves on top of the mixture's weights (true), or
  // weigh by the mixture alone (false). With 2 mm noise the mixture alone fits plain least squares
  // (every weight near 1) and the hidden side grows (tune seeds: p90 27 mm against 23 mm).
  bool robust_keep_loss = true;
  FitPrior prior = FitPrior::kNone;
  // Exponent bounds without a prior, in (0, 2): default [0.1, 1.9] (superquadric-model).
  double min_epsilon = 0.1;
  double max_epsilon = 1.9;
  // Points given to the final solve; a larger cloud is subsampled at random (deterministic in
  // `seed`). 0 = use every point. Default 1000: measured (README).
  std::size_t max_points = 1000;
  // Try the symmetric candidates (axis permutations, the 45 degree rotation with e2 -> 2 - e2)
  // on `candidate_points` points and polish only the best (true), or solve the principal-axis
  // guess alone (false).
  bool restarts = true;
  std::size_t candidate_points = 200;  // >= 11
  // The exponents (e1, e2) every candidate starts from, each in (0, 2), clamped to the prior's
  // bounds. Default (1, 1), an ellipsoid. (0.5, 1), a profile half-way to flat ends, finds
  // cylinders seen from the side that the ellipsoid start misses (it settles on a box-like solid
  // lying across the axis, a worse fit of the points than the truth: cylinder_4, 80 x 50 x 40 mm,
  // in 5 of 10 draws with 2 mm noise). Measured (README, session 7): random poses with the camera,
  // 2 mm noise, p90 Chamfer 3.85 -> 3.12 mm on seeds 2-11 (quick metric) and 3.01 -> 2.77 mm on
  // held-out seeds 12-21; but on the table-top scenes (`scenes=table plane=1`, seeds 2-11) 10 %
  // outliers 1.42 / 8.58 -> 1.49 / 18.99 mm (p90 / max) and noise p90 2.45 -> 2.51 mm, and on the
  // report seeds noise + outliers p90 2.28 -> 4.80 mm (box_1 2.2 -> 15.0 mm): so not the default.
  // (0.5, 0.5) also turned a 30 mm cube with 10 % outliers into a 4 mm plate.
  double start_epsilon1 = 1.0;
  double start_epsilon2 = 1.0;
  // Iteration limit of each candidate solve (>= 1); candidates only rank the basins, the final
  // solve converges.
  int candidate_iterations = 50;
  // Screening (successive halving): every candidate first gets this many iterations (>= 0; 0 =
  // no screening, every candidate runs to `candidate_iterations`), then only the `candidate_keep`
  // cheapest (>= 1) continue. Off by default: at 12 or 20 iterations it saved under 10 % of the
  // work (the candidates converge in about that many) but picked a worse basin for one box with
  // 10 % outliers (12.6 mm instead of 1.8 mm, report seeds) and for the real bottle (README).
  int candidate_screen_iterations = 0;
  int candidate_keep = 1;
  // The runner-up candidate also gets the final solve when its ranking cost is within this share
  // of the best one's, and the cheaper final solve wins. Near ties are common between a box and
  // its 45 degree turned "diamond" (e2 -> 2 - e2), which the candidates' 200 points cannot tell
  // apart. >= 0; 0 = never. Default 0 (off): at 0.05 it adds a final solve to about a third of
  // noisy fits (+15-25 % work) and bought little on data it was not tuned on. Report seeds, 2 mm
  // noise: p90 unchanged with the camera, 6.03 -> 5.57 mm without; the 300-scene table-top batch
  // at 1 mm: median Chamfer 1.26 -> 1.24 mm (README). On the tune seeds it saved a noisy box
  // (27 -> 2.7 mm).
  double candidate_tie = 0.0;
  // Convergence tolerance of the candidate solves (> 0): 1e-4, ranking needs no more (README).
  // 1e-3 cut the work of noisy views by a third but picked a worse candidate for clean table-top
  // views (tests/fit_coverage_test.cpp).
  double candidate_tolerance = 1e-4;
  // Iteration limit of each solve (>= 1), and the solver's convergence tolerance (> 0; Ipopt
  // "tol", Ceres function/parameter tolerance, gradient tolerance 1e-2 x this). Default 1e-6:
  // 1e-7 cost 60 % more final iterations on noisy views for no measured accuracy (README).
  int max_iterations = 200;
  double tolerance = 1e-6;
  // Ceres final solve only, not with `robust` (there it made the median Chamfer with 2 mm
  // noise 2.41 instead of 1.94 mm, report seeds): also stop when an iteration lowers the objective by less than
  // k s^2 / N, s^2 the data's noise level (the median robustified squared residual at the start
  // over 0.455) and N the points (fit_ceres.cpp): a change of s^2 / N moves the parameters by
  // about one standard error. >= 0; 0 = `tolerance` alone. Default 0 (off): on the random views of
  // fit_accuracy_bench (seeds=report, 1,000 points, 2 mm noise) 0.3 cut the final solve from 22 to
  // 5 iterations and the noisy CPU time by about 40 % with the Chamfer no worse (viewpoint=1:
  // 2.09 / 5.78 -> 1.88 / 5.66 mm), but on the ray-cast table-top scenes of `sq-eval batch` (300
  // random objects, the scene's camera) it costs accuracy: median / p90 Chamfer at 1 mm noise
  // 1.55 / 4.40 mm off, 1.62 / 4.52 at 0.03, 1.72 / 4.52 at 0.1, 1.79 / 4.53 at 0.3; at 2 mm
  // 2.39 / 5.37 off, 2.73 / 5.63 at 0.3. A speed-for-accuracy knob, measured in the README. Clean
  // views (s^2 near 0) keep `tolerance` anyway. Also applied to the candidates it saved a third
  // of a noisy fit's work but left the flat box of tests/sq_fit_tool_test.cpp 3.9 mm above its
  // table; `tolerance` 1e-4 for all views stopped a cylinder with 10 % outliers early (2.2
  // instead of 0.4 mm).
  double noise_tolerance = 0.0;
  FitHessian ipopt_hessian = FitHessian::kGaussNewton;
  std::uint64_t seed = 1;
  // The table the object stands on (sq-filter's "plane", normal towards the object), in the
  // cloud's frame and units. A single view from above sees no bottom, and the fit otherwise grows
  // the hidden side through the table. With a plane, every solve adds the one-sided penalty
  // support_weight min(0, g)^2 on g, the height of the superquadric's lowest point above the
  // plane (exact support function, sq/fit/fit_support.h), in units of the object scale. Unset = none.
  std::optional<Plane> support_plane;
  // mu of that penalty (> 0), against a data term of order sigma^2; default 1e4 leaves violations
  // well below 1 mm on 5 cm objects (tests/fit_support_test.cpp).
  double support_weight = 1e4;
  // The camera centre (sensor origin) the cloud was seen from, in the cloud's frame and units.
  // With it every solve adds the visible-coverage term (lib/fit/src/fit_coverage.h): the model's
  // surface that faces the camera must have observed points near it, which pins the far edges of
  // the visible faces and, through the silhouette, the hidden depth that the data term leaves
  // free. The candidates are ranked with it and the final solve has it. Unset = no such term (the
  // fit is then exactly as without this option). Measured (README, sq-fit): at 1,000 points with
  // 2 mm noise the 90th percentile Chamfer drops from 10.9 to about 6 mm.
  std::optional<Vector3d> viewpoint;
  // The size prior's weight k (as `size_penalty`) when a viewpoint is given; it replaces
  // `size_penalty` then. >= 0; default 0: with the coverage term the prior made noisy fits worse
  // (README).
  double viewpoint_size_penalty = 0.0;
  // Weight w of the coverage term (> 0), against the data term's mean robust loss: the term is w
  // times the area-weighted mean, over the visible surface, of the bounded loss below. Default 1
  // (3 measured the same).
  double coverage_weight = 1.0;
  // When the final model reaches more than this many times the points' half-extent along one of
  // its axes (a hidden depth grown far behind the data), it is solved again from that size cut
  // back to the data, and the cheaper of the two wins. > 1, or 0 to disable. Default 2.5 (a
  // visible hemisphere of a ball spans half its radius: ratio 2). With or without a viewpoint
  // (without one since session 6: 2 mm noise p90 17.8 -> 7.2 mm on the tune seeds, README).
  double coverage_clamp_factor = 2.5;
  // Surface samples: an n x n grid per face of the unit cube projected radially onto the
  // surface, 6 n^2 in all, about half of them facing the camera. n in [1, 32]; default 6 (4 was
  // worse, 8 no better).
  int coverage_samples = 6;
  // Dead zone d0 of a sample's distance to its nearest observed point, as a multiple (>= 0) of the
  // median nearest-neighbour distance between the observed points: a sample between points of a
  // well-fitted surface costs nothing. Default 3: at 1.5 the edges of clean fits were pulled in
  // (median Chamfer 0.68 -> 0.94 mm, tuning seeds, quick metric).
  double coverage_dead_zone = 3.0;
  // Cap c of the per-sample loss rho(s) = c^2 s / (s + c^2) (Geman-McClure, bounded by c^2), as a
  // share of the object scale, in (0, 1]: a hole in the data costs a bounded amount.
  double coverage_cap = 0.05;
};

// Ok when every field is in its documented range (kInvalidArgument naming the field otherwise).
Status ValidateFitOptions(const FitOptions& options);

struct FitResult {
  Superquadric superquadric;  // in the cloud's frame and units
  FitSolver solver = FitSolver::kCeres;
  FitCost cost_form = FitCost::kFe1;
  std::string status;        // the solver's termination ("Solve_Succeeded", "CONVERGENCE", ...)
  bool converged = false;    // the solver reported convergence (not an iteration limit)
  double cost = 0.0;         // final mean robustified squared residual, normalised units
  int iterations = 0;        // of the final solve
  double time_ms = 0.0;      // wall time of the whole fit, validation to result
  std::size_t points_in = 0;    // cloud size
  std::size_t points_used = 0;  // points in the final solve
  std::size_t sparse_dropped = 0;  // of the subset, rejected as sparse before the fit
  // The noise sigma measured by the denoising's local fits (cloud units; 0 when it is off), and
  // whether the points were moved (FitOptions::denoise_neighbours).
  double noise_sigma = 0.0;
  bool denoised = false;
  bool tie_solved = false;      // the runner-up candidate also got the final solve (candidate_tie)
  int restarts = 0;             // candidate initial guesses tried (1 without restarts)
  // Residual evaluations summed over points, candidates and final solve: the fit's work, a
  // measure of speed that does not depend on the machine's load.
  std::size_t point_evaluations = 0;
  int best_candidate = 0;       // index of the candidate that won
  double scale_m = 1.0;         // the normalisation scale, in the cloud's units
  std::optional<Vector3d> viewpoint;  // FitOptions::viewpoint, when the fit had one
  double rms_distance = 0.0;    // RMS radial distance of the used points to the surface, cloud units
  double inlier_share = 0.0;    // share of used points within 3 loss scales of the surface
  // "cauchy" (or the loss's name) by default; "mixture" with FitOptions::robust, which also
  // fills: the mean posterior inlier probability of the used points, the number with
  // probability > 0.5, the estimated noise sigma (cloud units) and outlier share w_o, and the
  // mean log-likelihood of the points under the mixture (normalised units).
  std::string outlier_model = "cauchy";
  double inlier_weight_share = 0.0;
  std::size_t inlier_weight_count = 0;
  double mixture_sigma = 0.0;
  double mixture_outlier_share = 0.0;
  double mixture_log_likelihood = 0.0;
  // With a support plane: the signed height of the model's lowest point above it, cloud units
  // (negative = below the table); NaN without a plane.
  double lowest_point_height = std::numeric_limits<double>::quiet_NaN();

  // {"superquadric": SuperquadricToJson(...), "fit": {"solver", "status", "cost", "iterations",
  //  "time_ms", "points_in", "points_used", "restarts", ...}} (docs/design.md).
  nlohmann::json ToJson() const;
};

// kInvalidInput for an unusable cloud (too few points, all equal, collinear, planar),
// kInvalidArgument for bad options, kSolverFailure when no valid superquadric comes out.
Expected<FitResult> FitSuperquadric(const PointCloud& cloud, const FitOptions& options = {});

// The checks of step 1 on their own: ok, or kInvalidInput saying what is wrong with the points.
Status ValidateFitCloud(const std::vector<Eigen::Vector3d>& points);

}  // namespace sq
