// Fitting one superquadric to a single-view point cloud (paper Eq. 2, docs/method.md section 2).
//
// FitSuperquadric(cloud, options) -> FitResult. The pipeline:
//   1. validate the cloud (>= 11 points, not all equal, not collinear, not planar: covariance
//      eigenvalues), then draw a deterministic random subset of `sampling.max_points` points;
//   2. normalise: centre on the centroid, rotate into the principal axes and divide by a scale
//      (the largest half-extent), so the problem the solver sees does not depend on the cloud's
//      frame or units (the same cloud in millimetres gives the same shape, scaled by 1000);
//   3. build candidate initial guesses (the principal-axis box, its axis permutations, the EMS 45
//      degree rotation with e2 -> 2 - e2), solve each on a small subset, keep the best;
//   4. polish the best candidate on all `sampling.max_points` points with Ipopt or Ceres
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
// kLm: the fit's own dense Levenberg-Marquardt (fit_lm.cpp), Ceres' LEVENBERG_MARQUARDT trust
// region as the fit configures it without Ceres' per-evaluation overhead; kCeres: Ceres itself.
enum class FitSolver { kIpopt, kCeres, kLm };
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
const char* FitSolverName(FitSolver solver);  // "ipopt", "ceres", "lm"
const char* FitLossName(FitLoss loss);      // "none", "cauchy", "huber"
const char* FitPriorName(FitPrior prior);   // "none", "box", "cylinder", "sphere"
const char* FitHessianName(FitHessian hessian);  // "lbfgs", "gauss-newton"
Expected<FitCost> ParseFitCost(const std::string& name);
Expected<FitSolver> ParseFitSolver(const std::string& name);
Expected<FitLoss> ParseFitLoss(const std::string& name);
Expected<FitPrior> ParseFitPrior(const std::string& name);
Expected<FitHessian> ParseFitHessian(const std::string& name);

// The options of FitSuperquadric, grouped by the stage they steer. Sizes and distances given
// "in units of the object scale" are shares of the largest robust half-extent of the cloud along
// its principal axes (step 2 above), so that they do not depend on the cloud's units.
// The distance of an estimated camera from the points' centroid, in object scales (the largest
// robust half-extent): 3-12 cm objects seen from 0.3-0.5 m are 2.5-17 scales away.
inline constexpr double kEstimatedCameraDistance = 6.0;

struct FitOptions {
  // Every solve: the optimiser, the residual and the final solve's stopping rules.
  struct Solve {
    // Optimiser. Levenberg-Marquardt: as accurate as Ipopt on the same model and several times
    // faster (docs/results.md); lm rather than ceres: the same minima (tests/fit_lm_test.cpp,
    // fit_generators_bench) at 20 % fewer instructions a fit (callgrind, fit_bench BM_FitLm/1000).
    FitSolver solver = FitSolver::kLm;
    // Residual form r_i (FitCost). fe1: the most accurate form measured (docs/results.md).
    FitCost cost = FitCost::kFe1;
    // Solves of the kEuclidean fixed-point iteration in the final solve (the candidates get 1);
    // >= 1.
    int euclidean_rounds = 3;
    // Iteration limit of the final solve (and of its diamond and cut-back solves); >= 1. A bound on
    // the worst case. Not 50: lm's tuning fits are the same there (p90 and max within 0.6 %), but
    // Ceres and Ipopt final solves reach 50 iterations on 13 and 18 of 60 paper scenes (`sq-eval
    // batch --objects paper --solvers both --noise 0.002`; toy_car Ipopt p90 Chamfer 1.05 -> 16.46 mm).
    int max_iterations = 200;
    // Convergence tolerance of the final solve: Ipopt "tol", Ceres function and parameter
    // tolerance (gradient tolerance 1e-2 x this); > 0. Not 1e-7: 60 % more final iterations on
    // noisy views for no measured accuracy.
    double tolerance = 1e-6;
    // Ipopt's Hessian (Ipopt only): the Gauss-Newton matrix 2 J^T J of the residuals, or L-BFGS.
    FitHessian ipopt_hessian = FitHessian::kGaussNewton;
    // Cut-back second start: when the final model reaches more than this many times the points'
    // half-extent along one of its axes (a hidden depth grown far behind the data), it is solved
    // again from that size cut back to the data and the cheaper of the two wins; with or without
    // a viewpoint. > 1, or 0 = off. 2.5: a visible hemisphere of a ball spans half its radius
    // (ratio 2); without a viewpoint it takes the 2 mm noise p90 Chamfer from 17.8 to 7.2 mm (tune
    // seeds).
    double clamp_factor = 2.5;
    // The hidden-depth bound (docs/method.md section 2.9.2), with a viewpoint (given or estimated):
    // no semi-axis along the view runs away. The model's centre lies no farther from the camera
    // than the deepest observed point (2 % quantile; with a support plane, of the points and their
    // feet on it), less the perspective gap r^2 / D (r the points' largest distance across the view
    // direction, D the camera's distance: the gap for a sphere). A superquadric is convex and
    // centrally symmetric: its far side lies as far behind the centre as its near side, which the
    // points hold at the visible front, lies before it, so its reach along the view is bounded by
    // the visible depth. A one-sided penalty of weight support.weight in the final solve; a prior
    // that gives way where the points show a deeper body: the solve repeated without it wins when
    // the points' distances to its surface (plus coverage) cost less than 0.6 as much.
    bool depth_bound = true;
  };
  Solve solve;

  // The robust loss rho on the squared residuals (FitLoss).
  struct Loss {
    FitLoss kind = FitLoss::kCauchy;
    // Its scale c, in units of the object scale; (0, 1]. 0.02: 1 mm for a 5 cm object.
    double scale = 0.02;
  };
  Loss loss;

  // The size prior of the final solve: lambda ((a1 + a2 + a3) / 3)^2, sizes in units of the object
  // scale, lambda = k sigma^2 with sigma the robust spread (1.4826 x median absolute radial
  // distance) of the points around the best candidate, in the same units. A partial view
  // constrains the hidden depth only through the curvature of the visible side; with noise the
  // data term is nearly flat along it, and the prior picks the smallest model the data allows
  // (it vanishes on clean data). Only without a camera (no `coverage.viewpoint` and no estimate):
  // with the coverage term the prior makes noisy fits worse (docs/results.md).
  struct SizePrior {
    // k; >= 0, 0 = off. 0.1: without it (and without a camera) noisy views fit catastrophically
    // (p90 Chamfer 44 mm), at 0.3 the real superquadric-lib bottle shrinks from 176 to 133 mm.
    double weight = 0.1;
  };
  SizePrior size_prior;

  // Sparse-point rejection before the fit: a point whose distance to its k-th nearest neighbour
  // exceeds `factor` x the median of that distance is dropped (uniform outliers are far sparser
  // than a sampled surface).
  struct SparseRejection {
    // k; >= 0, 0 = off. Kept: off takes the slab bbox10 p90 Chamfer from 1.84 to 14.3 mm
    // (fit_generators_bench tuning generators, camera not given; 15.4 mm with it).
    int neighbours = 8;
    double factor = 3.0;  // > 1
    // Outlier clusters (fit_components.cpp): each point is linked to those of its k nearest
    // neighbours within the same threshold, and a connected component with less than this share
    // of the points is dropped (a view of one object is one connected sample; a sparse point is a
    // component of one). [0, 1), 0 = the sparse test alone. Kept: 0 takes the endon sphere20 p90
    // Chamfer from 3.02 to 4.56 mm (5.22 to 7.94 mm with the camera; tuning generators).
    double min_component_share = 0.05;
  };
  SparseRejection sparse;

  // Moving-least-squares denoising after the sparse rejection (fit_denoise.cpp): every point is
  // moved onto a quadric height field fitted by weighted least squares to its k nearest
  // neighbours, when the noise measured by leave-one-out fits to each point's 12 nearest others
  // (1.4826 x the median residual) exceeds `min_noise` x the median nearest-neighbour spacing. The
  // solves see the moved points; FitResult::rms_distance and inlier_share are measured on the
  // points as given. Not with `robust`: the mixture models the noise itself, and smoothing first
  // draws 40 % outliers into the surface (median Chamfer 0.68 -> 1.53 mm, tune seeds). With 2 mm
  // noise at 1,000 points it takes the median / p90 Chamfer from 2.54 / 5.42 to 1.48 / 2.98 mm
  // (tune seeds).
  struct Denoise {
    // k; 0 = off, else >= 6. 30: 16 leaves more noise (p90 7.9 mm), 40 rounds edges (median 1.8 mm).
    // Kept: off takes the table noise2 p90 Chamfer from 2.26 to 4.72 mm (tuning generators).
    int neighbours = 30;
    // The least measured noise, as a share of the point spacing, that is denoised; >= 0. 0.3: clean
    // views measure up to 0.18 (boxes with few points and many edges), 2 mm noise 0.6-1.1. Kept:
    // 0 (always denoise) takes the endon shell10 p90 Chamfer from 2.10 to 12.8 mm (tuning
    // generators).
    double min_noise = 0.3;
  };
  Denoise denoise;

  // The outlier model (sq-fit --robust; after EMS, Liu et al. CVPR 2022): after the candidates,
  // EM rounds of a Gaussian-plus-uniform mixture on the radial distances (fit_mixture.cpp), every
  // point weighted by its posterior probability of lying on the surface, the noise sigma and the
  // outlier share estimated from the data; then candidate switching: the 45 degree symmetric
  // alternative and the runners-up, each refined the same way, and the likeliest under the
  // mixture wins. The final solve keeps the last weights.
  struct Robust {
    bool enabled = false;     // not with the kEuclidean cost (both weight the residuals)
    int rounds = 3;           // EM rounds per start; >= 1
    int iterations = 15;      // iteration limit of each weighted solve; >= 1
    double tolerance = 1e-4;  // convergence tolerance of each weighted solve, as the candidates'; > 0
    // Runners-up of the candidate stage that also get the EM rounds in candidate switching; >= 0.
    int switch_candidates = 1;
    // Points of the switched starts' EM rounds but their last (a random subset of the used points,
    // >= 11; 0 = all): the first start's rounds, every last round and every likelihood use all of
    // them. 300, not 0: the switched starts are half a 20-40 %-outlier fit's work; the 24 tuning
    // rows' median work falls 10-30 %, p90 Chamfer within 0.3 mm but table sphere20 1.29 -> 1.57.
    // Not every round on the subset: slab sphere20 p90 0.90 -> 1.59 mm, plate bbox20 1.02 -> 1.31.
    std::size_t switch_points = 300;
    // Robust initialisation: the principal frame, the extents and the candidates' points come
    // from the dense core, the points whose distance to their k-th nearest neighbour is at most
    // `core_factor` x the median one, when it drops at least `core_min_share` of the points left
    // by the sparse rejection (else from all of them). That rejection keeps about 28 % outliers in
    // a view with 40 %, which pull the frame and the extents so far that every candidate starts in
    // a wrong basin; the core at 1.5 keeps about 6 % and drops 0.3 % of the surface points (tune
    // seeds). Share 0.1: the core drops 1-5 % of clean or noisy views, 4-8 % with 10-20 % outliers
    // and 16-30 % with 40 %, and is worse than all the points on one clean view.
    int core_neighbours = 8;      // k; >= 1
    double core_factor = 1.5;     // 0 = off, else > 1
    double core_min_share = 0.1;  // [0, 1)
    // Keep `loss` in the weighted solves on top of the mixture's weights (true), or weigh by the
    // mixture alone (false). True: with 2 mm noise the mixture alone fits plain least squares
    // (every weight near 1) and the hidden side grows (p90 Chamfer 27 mm against 23 mm, tune seeds).
    bool keep_loss = true;
  };
  Robust robust;

  // The candidate initial guesses (step 3 above), solved on a small subset and ranked; only the
  // best gets the final solve (and its turned alternative, see diamond_epsilon2). Not a screening
  // of the candidates (successive halving: at 12 or 20 iterations it saved under 10 % of the work
  // but picked a worse basin for a box with 10 % outliers, 12.6 instead of 1.8 mm, report seeds)
  // nor a final solve for a runner-up within a cost share (at 0.05 +15-25 % work for 300
  // table-top scenes at 1 mm, median Chamfer 1.26 -> 1.24 mm): the diamond second start is the
  // case those near ties were.
  struct Candidates {
    // Try the symmetric candidates (axis permutations, the 45 degree rotation with e2 -> 2 - e2)
    // (true), or solve the principal-axis guess alone (false). Kept: false takes the endon clean
    // p90 Chamfer from 1.94 to 15.5 mm (tuning generators).
    bool restarts = true;
    std::size_t points = 200;  // points of the candidate solves (a random subset); >= 11
    // Iteration limit of each candidate solve; >= 1. The candidates only rank the basins, the
    // final solve converges. Not 20: the endon sphere20 p90 Chamfer 3.02 -> 4.04 mm (tuning
    // generators).
    int iterations = 50;
    // The "diamond": a final model with e2 above this (a section with concave sides and corners on
    // its x and y axes, which can imitate a box turned 45 degrees about z) is solved again from
    // its turned alternative (the 45 degree rotation about z with e2 -> 2 - e2, as among the
    // candidates), and the cheaper final solve wins; a genuinely pinched shape keeps its e2.
    // (1, 2], 2 = never.
    double diamond_epsilon2 = 1.5;
    // Convergence tolerance of the candidate solves; > 0. Not 1e-3: it cut the work of noisy views
    // by a third but picked a worse candidate for clean table-top views (fit_coverage_test.cpp);
    // on the tuning generators 16-20 % less work, the endon sphere20 p90 Chamfer 3.02 -> 4.04 mm.
    double tolerance = 1e-4;
    // The exponents (e1, e2) every candidate starts from, each in (0, 2), clamped to the exponent
    // bounds. The ellipsoid (1, 1): (0.5, 1), half-way to flat ends, finds cylinders seen from the
    // side that (1, 1) misses (random poses, 2 mm noise: p90 Chamfer 3.01 -> 2.77 mm on seeds
    // 12-21) but is worse elsewhere (report seeds, noise + outliers: p90 2.28 -> 4.80 mm).
    double start_epsilon1 = 1.0;
    double start_epsilon2 = 1.0;
    // A second start per principal axis from the pinched exponents (e, e) (clamped to the
    // exponent bounds): from (1, 1) the candidate solves of a pinched shape (an exponent 1.2-1.9)
    // turn to the box-like basin, with an axis permutation or e2 -> 2 - e2, which the turned
    // candidate does not undo when the section's sizes differ. (1, 2), or 0 = off. 1.5: tuning
    // generator star, clean, median / p90 Chamfer 0.43 / 3.31 -> 0.40 / 1.48 mm (camera not
    // given), 0.42 / 1.92 -> 0.39 / 0.67 mm (given); 1.6: 2.39 / 0.92 mm. Costs three candidate
    // solves: median work +40-90 % (fit_generators_bench med_kev, random clean 18 -> 32; fit_bench
    // BM_FitLm/1000 22.6k -> 30.4k evaluations). Off by default: not worth a third more time on the
    // non-pinched tuning generators, where it moves no p90 by more than 0.2 mm but slab noise2's
    // (12.83 -> 13.50 mm).
    double pinched_start = 0.0;
  };
  Candidates candidates;

  // Bounds on the exponents (e1, e2).
  struct Exponents {
    // The ICRA 2018 follow-up's shape priors (FitPrior); kNone = [min, max] below.
    FitPrior prior = FitPrior::kNone;
    // Without a prior: 0 < min < max < 2. [0.1, 1.9], as superquadric-model.
    double min = 0.1;
    double max = 1.9;
  };
  Exponents exponents;

  // The table the object stands on. A single view from above sees no bottom, and the fit
  // otherwise grows the hidden side through the table. With a plane every solve adds the one-sided
  // penalty weight min(0, g)^2 on g, the height of the superquadric's lowest point above the plane
  // (exact support function, sq/fit/fit_support.h), in units of the object scale.
  struct Support {
    // sq-filter's "plane", normal towards the object, in the cloud's frame and units (unit normal,
    // finite offset); unset = no table.
    std::optional<Plane> plane;
    // mu of the penalty, against a data term of order sigma^2; > 0. 1e4 leaves violations well
    // below 1 mm on 5 cm objects (fit_support_test.cpp).
    double weight = 1e4;
    // The object stands on the plane: the penalty is two-sided, mu g^2, so that the model touches
    // the plane rather than floating above it (true), or only keeps it above (false).
    bool touch = true;
  };
  Support support;

  // The visible-coverage term (fit_coverage.h): the model's surface that faces the camera must
  // have observed points near it, which pins the far edges of the visible faces and, through the
  // silhouette, the hidden depth the data term leaves free. The candidates are ranked with it and
  // the final solve has it. At 1,000 points with 2 mm noise it takes the p90 Chamfer from 10.9 to
  // about 6 mm (docs/results.md).
  struct Coverage {
    // The camera centre (sensor origin), in the cloud's frame and units (finite); unset = no
    // coverage term (the other fields here are then unused).
    std::optional<Vector3d> viewpoint;
    // Without `viewpoint`: estimate the viewing side from the points (fit_viewpoint.cpp: the
    // direction of the mean local normal, the side towards which the points' cap bulges) and put
    // the camera that way at kEstimatedCameraDistance object scales from the points' centroid;
    // false = no coverage term and no depth bound without a viewpoint.
    bool estimate = true;
    // A camera position the input suggests without certainty (a zero PCD VIEWPOINT, which tools
    // write that do not know the sensor, but also what a camera-frame cloud has): used instead of
    // the estimate when it lies on the estimated side (within 60 degrees of the estimated
    // direction, seen from the points' centroid). Unused with `viewpoint`.
    std::optional<Vector3d> suggested_viewpoint;
    // Weight w, against the data term's mean robust loss: the term is w times the area-weighted
    // mean, over the visible surface, of the bounded per-sample loss; > 0. 1 (3 measured the same).
    double weight = 1.0;
    // Surface samples: an n x n grid per face of the unit cube projected radially onto the
    // surface, 6 n^2 in all, about half of them facing the camera. n in [1, 32]; 6: 4 measured
    // worse, 8 no better.
    int samples = 6;
    // Dead zone d0 of a sample's distance to its nearest observed point, as a multiple of the
    // median nearest-neighbour distance between the observed points (a sample between points of a
    // well-fitted surface costs nothing); >= 0. Not 1.5: it pulls in the edges of clean fits
    // (median Chamfer 0.68 -> 0.94 mm, tune seeds).
    double dead_zone = 3.0;
    // Cap c of the per-sample loss rho(s) = c^2 s / (s + c^2) (Geman-McClure, bounded by c^2), in
    // units of the object scale, so that a hole in the data costs a bounded amount; (0, 1].
    double cap = 0.05;
  };
  Coverage coverage;

  // The points the solves see.
  struct Sampling {
    // Points of the final solve: a larger cloud is subsampled at random; 0 = every point, else
    // >= 11. 1000: measured (docs/results.md).
    std::size_t max_points = 1000;
    std::uint64_t seed = 1;  // of the random subsets (the fit is deterministic in it)
  };
  Sampling sampling;
};

// Ok when every field is in its documented range (kInvalidArgument naming the field otherwise).
Status ValidateFitOptions(const FitOptions& options);

struct FitResult {
  Superquadric superquadric;  // in the cloud's frame and units
  FitSolver solver = FitSolver::kLm;
  FitCost cost_form = FitCost::kFe1;
  std::string status;        // the solver's termination ("Solve_Succeeded", "CONVERGENCE", ...)
  bool converged = false;    // the solver reported convergence (not an iteration limit)
  double cost = 0.0;         // final mean robustified squared residual, normalised units
  int iterations = 0;        // of the final solve
  double time_ms = 0.0;      // wall time of the whole fit, validation to result
  std::size_t points_in = 0;    // cloud size
  std::size_t points_used = 0;  // points in the final solve
  std::size_t sparse_dropped = 0;  // of the subset, dropped as sparse or in a small cluster (FitOptions::sparse)
  // The noise sigma measured by the denoising's local fits (cloud units; 0 when it is off), and
  // whether the points were moved (FitOptions::denoise).
  double noise_sigma = 0.0;
  bool denoised = false;
  bool diamond_solved = false;  // the turned alternative also got the final solve (candidates.diamond_epsilon2)
  int restarts = 0;         // candidate initial guesses tried (1 without candidates.restarts)
  // Residual evaluations summed over points, candidates and final solve: the fit's work, a
  // measure of speed that does not depend on the machine's load.
  std::size_t point_evaluations = 0;
  int best_candidate = 0;       // index of the candidate that won
  double scale_m = 1.0;         // the normalisation scale, in the cloud's units
  // The camera the coverage term and the depth bound used (cloud frame and units), and how it was
  // obtained: "given" (FitOptions::coverage.viewpoint), "suggested" (coverage.suggested_viewpoint,
  // on the estimated side), "estimated" (from the points); empty = none.
  std::optional<Vector3d> viewpoint;
  std::string viewpoint_source;
  double rms_distance = 0.0;    // RMS radial distance of the used points to the surface, cloud units
  double inlier_share = 0.0;    // share of used points within 3 loss scales of the surface
  // "cauchy" (or the loss's name) by default; "mixture" with FitOptions::robust.enabled, which also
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
