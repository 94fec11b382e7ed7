// Private to the fit module: the viewpoint-aware model-to-data ("visible coverage") term of
// FitOptions::coverage.viewpoint.
//
// Every data term of the fit is data-to-model: it asks each observed point to lie near the
// surface. Nothing there penalises model surface that the camera would have seen but where no
// point was observed, so with noise the far edges of the visible faces and the hidden depth are
// free (the data term is flat along them) and the fit grows or, with F^e1's volume factor,
// collapses. With the camera position known, the surface that faces the camera is the visible
// surface (a superquadric with exponents in (0, 2) is convex), and each part of it should have an
// observed point near it. The term
//
//     C(x) = w sum_j (A_j / A) rho( max(0, |X_j(x) - q_nn(j)| - d0)^2 )
//
// sums over fixed surface samples j that face the camera (frozen within a solve, refreshed
// between solves with their shares A_j / A of the visible surface's projected area, A_j the
// sample's area times the cosine between its normal and the ray to the camera: a camera sees
// a patch with about that many points, so a surface seen at a grazing angle, where a real sensor
// returns few or no points, asks for little coverage), with X_j the sample's position, q_nn(j) its
// nearest observed point (looked up at every evaluation: the distance to a point set is
// continuous, its gradient exact almost everywhere), d0 a dead zone of the order of the point
// spacing (a sample between points on a well-fitted surface costs nothing) and rho the bounded
// Geman-McClure loss rho(s) = c^2 s / (s + c^2), so that a hole in real data costs at most c^2
// per unit of area share.
//
// Samples: the radial projections of an n x n grid of cell centres u on each face of the unit
// cube. With F's homogeneity, X(x) = R(w) (a o s(u, e)) + t where s = u F1(u; e)^(-e1/2) and F1 is
// F with unit sizes: the samples' parameters do not depend on the sizes, and their positions have
// closed-form derivatives with respect to all 11 parameters (CoverageSample).
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>

#include "fit_problem.h"
#include "sq/fit/fit_cost.h"

namespace sq::internal {

using CoverageJacobian = Eigen::Matrix<double, 3, kFitParameterCount>;

// The sample with unit-cube direction u (every |u_k| > 0) at x, in the normalised frame, and
// when `jacobian` is not null dX/dx (3 x 11).
Vector3d CoverageSample(const FitFrame& frame, const Vector3d& u, CoverageJacobian* jacobian);

// The robustified residual of one sample against a fixed target point q: sqrt(share) times
// sqrt(rho(max(0, |X - q| - dead_zone)^2)) with rho(s) = cap^2 s / (s + cap^2), and its exact
// derivative when `jacobian` is not null.
double CoverageResidual(const FitFrame& frame, const Vector3d& u, const Vector3d& target, double dead_zone,
                        double cap, double share, FitJacobianRow* jacobian);

class CoverageTerm {
 public:
  // `targets`: the observed points, normalised frame (the tree is built once here); `camera`:
  // the camera centre in the same frame; `per_face`: n (>= 1); `dead_zone_factor`: d0 as a
  // multiple of the median nearest-neighbour distance between the targets; `cap`: c, normalised
  // units; `weight`: w.
  CoverageTerm(const std::vector<Vector3d>& targets, const Vector3d& camera, int per_face, double dead_zone_factor,
               double cap, double weight);
  ~CoverageTerm();

  // Freezes the samples facing the camera at x and their area shares.
  void Refresh(const FitVector& x);
  std::size_t active_count() const { return active_.size(); }
  // Writes the active samples' residuals (and Jacobian rows) at x into rows row0, row0 + 1, ...
  // of the non-null outputs; returns their squared sum.
  double Evaluate(const FitFrame& frame, Eigen::Index row0, Eigen::VectorXd* residuals, FitJacobian* jacobian) const;
  // The nearest target of a normalised-frame point.
  const Vector3d& Nearest(const Vector3d& p) const;
  double dead_zone() const { return dead_zone_; }
  // Only samples whose normal makes a cosine above this with the ray to the camera count (0: all
  // that face it). An estimated camera's direction is uncertain: the surface it sees at a grazing
  // angle may have been hidden.
  void set_min_facing(double cosine) { min_facing_ = cosine; }

 private:
  struct Tree;
  const std::vector<Vector3d>& targets_;
  std::unique_ptr<Tree> tree_;
  Vector3d camera_;
  std::vector<Vector3d> directions_;  // unit-cube cell centres
  std::vector<Eigen::Matrix<double, 3, 2>> tangents_;  // half-cell steps along the face
  double dead_zone_ = 0.0, cap_ = 0.0, weight_ = 0.0, min_facing_ = 0.0;
  std::vector<int> active_;
  std::vector<double> share_;  // w A_j / A of the active samples
};

}  // namespace sq::internal
