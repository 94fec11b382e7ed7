// The fit's own Levenberg-Marquardt (lib/fit/src/fit_lm.cpp) against Ceres' on the same
// normalised problems: noisy partial samples of random superquadrics, the robust fe1 residual,
// started from perturbed truths, with the candidates' and the final solve's stopping rules.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "../lib/fit/src/fit_problem.h"
#include "sq/core/superquadric.h"

namespace sq::fit_lm_test {
namespace {

struct Case {
  std::vector<Vector3d> points;
  internal::FitProblem problem;
};

// Points of the half of a random superquadric facing +z (a single view), 2 % noise, and a
// start with every parameter perturbed.
Case RandomCase(std::uint64_t seed, std::size_t count, double tolerance, int iterations) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  Superquadric truth;
  truth.size = Vector3d(0.4 + 0.6 * u(rng), 0.4 + 0.6 * u(rng), 0.3 + 0.6 * u(rng));
  truth.epsilon = Eigen::Vector2d(0.2 + 1.2 * u(rng), 0.2 + 1.2 * u(rng));
  truth.rotation = RotationFromRpy(Vector3d(u(rng) - 0.5, u(rng) - 0.5, 3.0 * u(rng)));
  truth.center = Vector3d(0.1 * g(rng), 0.1 * g(rng), 0.1 * g(rng));
  Case c;
  for (const Vector3d& p : SampleSurfaceUniform(truth, 3 * count, seed)) {
    if (c.points.size() == count) break;
    if (p.z() < truth.center.z()) continue;
    c.points.push_back(p + 0.02 * Vector3d(g(rng), g(rng), g(rng)));
  }
  internal::FitProblem& problem = c.problem;
  problem.points = &c.points;
  problem.cost = FitCost::kFe1;
  problem.loss = FitLoss::kCauchy;
  problem.loss_scale = 0.02;
  problem.tolerance = tolerance;
  problem.max_iterations = iterations;
  problem.lower << Vector3d::Constant(1e-3), 0.1, 0.1, Vector3d::Constant(-2.0), Vector3d::Constant(-2 * M_PI);
  problem.upper << Vector3d::Constant(2.0), 1.9, 1.9, Vector3d::Constant(2.0), Vector3d::Constant(2 * M_PI);
  FitVector start;
  start << truth.size * (1.0 + 0.3 * u(rng)), 1.0, 1.0, truth.center + Vector3d(0.1 * g(rng), 0.1 * g(rng), 0.0),
      RotationVectorFromRotation(truth.rotation * RotationFromRpy(Vector3d(0.2 * g(rng), 0.2 * g(rng), 0.3 * g(rng))));
  problem.start = start;
  return c;
}

// Both solvers from the same starts. These partial views have several nearby minima, and the two
// line searches part ways now and then after a second contraction (Ceres interpolates through all
// the samples, fit_lm.cpp through the last): the same minimum (cost
// within 1 %, parameters within 0.02 normalised units) on most cases, a clearly lower cost (by
// 5 %) about as often for one as for the other, and about as many iterations.
void ExpectSameMinima(std::size_t count, double tolerance, int iterations) {
  int same = 0, cases = 0, lm_lower = 0, ceres_lower = 0, lm_iterations = 0, ceres_iterations = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const Case c = RandomCase(seed, count, tolerance, iterations);
    const internal::SolveOutcome lm = internal::SolveWithLevenbergMarquardt(c.problem);
    const internal::SolveOutcome ceres = internal::SolveWithCeres(c.problem);
    ASSERT_TRUE(lm.usable) << "seed " << seed << ": " << lm.status;
    ASSERT_TRUE(ceres.usable) << "seed " << seed;
    EXPECT_TRUE((lm.x.array() >= c.problem.lower.array()).all() && (lm.x.array() <= c.problem.upper.array()).all());
    EXPECT_LE(lm.iterations, iterations);
    ++cases;
    lm_iterations += lm.iterations;
    ceres_iterations += ceres.iterations;
    if (lm.cost < 0.95 * ceres.cost) ++lm_lower;
    if (ceres.cost < 0.95 * lm.cost) ++ceres_lower;
    if (std::abs(lm.cost - ceres.cost) <= 0.01 * ceres.cost && (lm.x - ceres.x).lpNorm<Eigen::Infinity>() < 0.02)
      ++same;
  }
  std::printf("%d cases: %d same, lm lower %d, ceres lower %d, iterations %d / %d\n", cases, same, lm_lower,
              ceres_lower, lm_iterations, ceres_iterations);
  EXPECT_GE(same, 7 * cases / 10);
  EXPECT_LE(lm_lower, ceres_lower + 3);
  EXPECT_LE(ceres_lower, lm_lower + 3);
  EXPECT_NEAR(lm_iterations, ceres_iterations, 0.2 * ceres_iterations);
}

TEST(FitLevenbergMarquardt, FindsCeresMinimaWithTheCandidatesRules) { ExpectSameMinima(200, 1e-4, 50); }

TEST(FitLevenbergMarquardt, FindsCeresMinimaWithTheFinalSolvesRules) { ExpectSameMinima(1000, 1e-6, 200); }

TEST(FitLevenbergMarquardt, StaysInsideTheBoundsAndStopsAtTheIterationLimit) {
  Case c = RandomCase(7, 200, 1e-12, 3);
  c.problem.upper[0] = c.problem.lower[0] + 0.05;  // a size held near its lower bound
  const internal::SolveOutcome lm = internal::SolveWithLevenbergMarquardt(c.problem);
  ASSERT_TRUE(lm.usable);
  EXPECT_FALSE(lm.converged);
  EXPECT_EQ(lm.status, "NO_CONVERGENCE");
  EXPECT_EQ(lm.iterations, 3);
  EXPECT_LE(lm.x[0], c.problem.upper[0]);
  EXPECT_GE(lm.x[0], c.problem.lower[0]);
  EXPECT_LT(lm.cost, internal::EvaluateFit(c.problem, c.problem.start.cwiseMax(c.problem.lower).cwiseMin(c.problem.upper),
                                           nullptr, nullptr));
}

// FitProblem::hold_bounds on minima on a bound: the first size capped at 0.7 of the truth's and
// started there, the first exponent capped at 0.3. Holding the blocked variables the step descends
// along the bound; the projected step's line search fails there and the trust region shrinks
// (measured: a cost lower by 5 % on 22 of 30 cases, higher on 4, for 60 % of the point evaluations).
TEST(FitLevenbergMarquardt, HoldingTheBoundsReachesMinimaOnABoundWithLessWork) {
  std::size_t free_work = 0, held_work = 0;
  int cases = 0, held_higher = 0, held_lower = 0;
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    Case c = RandomCase(seed, 400, 1e-4, 50);
    c.problem.upper[0] = 0.7 * c.problem.start[0] / 1.15;
    c.problem.upper[3] = 0.3;
    c.problem.start[0] = c.problem.upper[0];
    c.problem.hold_bounds = false;
    const internal::SolveOutcome free = internal::SolveWithLevenbergMarquardt(c.problem);
    free_work += c.problem.point_evaluations;
    c.problem.point_evaluations = 0;
    c.problem.hold_bounds = true;
    const internal::SolveOutcome held = internal::SolveWithLevenbergMarquardt(c.problem);
    held_work += c.problem.point_evaluations;
    ASSERT_TRUE(free.usable && held.usable) << "seed " << seed;
    EXPECT_TRUE((held.x.array() >= c.problem.lower.array()).all() && (held.x.array() <= c.problem.upper.array()).all());
    ++cases;
    if (held.cost > 1.05 * free.cost) ++held_higher;
    if (held.cost < 0.95 * free.cost) ++held_lower;
  }
  std::printf("%d cases: held lower %d, higher %d, work held %zu / free %zu\n", cases, held_lower, held_higher,
              held_work, free_work);
  EXPECT_GE(held_lower, 15);
  EXPECT_LE(held_higher, 8);
  EXPECT_LT(static_cast<double>(held_work), 0.75 * static_cast<double>(free_work));
}

}  // namespace
}  // namespace sq::fit_lm_test
