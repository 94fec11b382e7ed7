// Private to the fit module: the Gaussian-plus-uniform outlier model of FitOptions::robust
// (fit_mixture.cpp explains the maths).
#pragma once

#include <vector>

#include "sq/fit/fit_cost.h"

namespace sq::internal {

struct MixtureState {
  double sigma = 0.0;          // inlier noise, normalised units; <= 0 = estimate on the first E-step
  double outlier_share = 0.2;  // w_o, the prior guess before the first E-step
  double min_sigma = 1e-4;     // floor of sigma (a clean fit would otherwise collapse it to 0)
  double min_outlier_share = 1e-3, max_outlier_share = 0.9;
  std::vector<double> weights;  // posterior inlier probability z_i of every point
};

// One E-step at x: fills state->weights, updates sigma and the outlier share; returns the mean
// log-likelihood of the points under the mixture before the update (the model-selection score
// between candidates).
double MixtureEStep(const std::vector<Vector3d>& points, const FitVector& x, MixtureState* state);

}  // namespace sq::internal
