// The outlier model of `FitOptions::robust` (after EMS, Liu et al., CVPR 2022): every
// point is a surface point with Gaussian noise or an outlier spread uniformly around the object.
//
// On the signed radial distance d_i of point i to the current model (normalised units):
//
//     p(d_i) = (1 - w_o) N(d_i; 0, sigma^2) + w_o / L
//
// with L the range of the distances (the uniform outliers' spread along d). The E-step gives each
// point its posterior probability of being a surface point,
//
//     z_i = (1 - w_o) N(d_i; 0, sigma^2) / p(d_i),
//
// and updates sigma^2 = sum z_i d_i^2 / sum z_i and w_o = 1 - mean z_i; the M-step refits the
// superquadric with the residuals weighted by sqrt(z_i) (a weighted least-squares problem, since
// the E-step's weights are frozen during it). Unlike a fixed robust loss the scale sigma and the
// outlier share are estimated from the data, so 40 % outliers and a clean surface are both
// handled without a tuned scale.
#include <algorithm>
#include <cmath>

#include "fit_mixture.h"

namespace sq::internal {

double MixtureEStep(const std::vector<Vector3d>& points, const FitVector& x, MixtureState* state) {
  const FitFrame frame(x);
  const std::size_t n = points.size();
  std::vector<double> d(n);
  double lo = 0.0, hi = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    d[i] = FitResidual(FitCost::kRadial, frame, points[i], nullptr);
    lo = std::min(lo, d[i]);
    hi = std::max(hi, d[i]);
  }
  // The outliers' density along d: uniform over the observed range (at least the object scale
  // 1, so that a clean cloud does not make the uniform component dense).
  const double uniform = 1.0 / std::max(hi - lo, 1.0);
  if (!(state->sigma > 0.0)) {
    // First E-step: sigma from the median absolute distance (robust to half the points being
    // outliers), w_o from the prior guess.
    std::vector<double> a(n);
    for (std::size_t i = 0; i < n; ++i) a[i] = std::abs(d[i]);
    std::nth_element(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(n / 2), a.end());
    state->sigma = std::max(1.4826 * a[n / 2], state->min_sigma);
  }
  state->weights.assign(n, 1.0);
  double log_likelihood = 0.0, sum_z = 0.0, sum_zd2 = 0.0;
  const double s2 = state->sigma * state->sigma;
  const double norm = 1.0 / std::sqrt(2.0 * M_PI * s2);
  for (std::size_t i = 0; i < n; ++i) {
    const double inlier = (1.0 - state->outlier_share) * norm * std::exp(-0.5 * d[i] * d[i] / s2);
    const double outlier = state->outlier_share * uniform;
    const double p = inlier + outlier;
    const double z = p > 0.0 ? inlier / p : 0.0;
    state->weights[i] = z;
    log_likelihood += std::log(std::max(p, 1e-300));
    sum_z += z;
    sum_zd2 += z * d[i] * d[i];
  }
  // M-step of the mixture's own parameters (the shape's is the weighted solve).
  if (sum_z > 0.0) state->sigma = std::max(std::sqrt(sum_zd2 / sum_z), state->min_sigma);
  state->outlier_share = std::clamp(1.0 - sum_z / static_cast<double>(n), state->min_outlier_share,
                                    state->max_outlier_share);
  return log_likelihood / static_cast<double>(n);
}

}  // namespace sq::internal
