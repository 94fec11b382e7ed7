// The fitting residuals and their exact first derivatives, shared by the Ipopt and Ceres solvers.
//
// The solver works in a normalised frame (see sq/fit/fit.h): points q are the cloud's points centred,
// rotated into the principal axes and divided by a scale. The 11 unknowns are
//
//     x = [a1 a2 a3 | e1 e2 | t (3) | w (3)]
//
// with the object frame given by p = R(w)^T (q - t), R(w) = exp([w]x) the rotation by |w| about
// w / |w| relative to the initial (principal-axis) frame. A rotation vector about the initial frame
// has no singularity near the start (unlike the ZYZ angles of the reference code), and the fit
// rarely turns more than 90 degrees from it.
//
// Chain rule: dr/dx = dr/dF * [dF/da, dF/de, -dF/dp R^T, dF/dp [p]x J_r(w)] plus the direct terms of
// each form, where J_r is the right Jacobian of SO(3): d(R(w)^T d)/dw = [p]x J_r(w).
#pragma once

#include <Eigen/Core>

#include "sq/core/superquadric.h"
#include "sq/fit/fit.h"

namespace sq {

constexpr int kFitParameterCount = 11;
using FitVector = Eigen::Matrix<double, kFitParameterCount, 1>;
using FitJacobianRow = Eigen::Matrix<double, 1, kFitParameterCount>;

// Indices into FitVector.
enum FitIndex : int { kFitSize = 0, kFitEpsilon = 3, kFitCenter = 5, kFitRotation = 8 };

// The superquadric that x describes, in the normalised frame.
Superquadric SuperquadricFromFitVector(const FitVector& x);

// The right Jacobian of SO(3): exp(w + dw) = exp(w) exp(J_r(w) dw) to first order.
Matrix3d SO3RightJacobian(const Vector3d& w);

// The raw residual of one point (normalised frame) for the given form, and, when `jacobian` is
// not null, its exact derivative with respect to x.
double FitResidual(FitCost cost, const FitVector& x, const Vector3d& q, FitJacobianRow* jacobian);

// What the residuals of all points share at one x, computed once per evaluation.
struct FitFrame {
  explicit FitFrame(const FitVector& x);
  FitVector x;
  Vector3d size;
  Eigen::Vector2d epsilon;
  Vector3d center;
  Matrix3d rotation;        // R(w)
  Matrix3d right_jacobian;  // J_r(w)
  double sqrt_volume;       // sqrt(a1 a2 a3)
};
double FitResidual(FitCost cost, const FitFrame& frame, const Vector3d& q, FitJacobianRow* jacobian);

// Robustification: replaces (r, dr/dx) by r~ = sign(r) sqrt(rho(r^2)) and its exact derivative,
// so that sum r~^2 = sum rho(r^2) and any least-squares solver minimises the robust cost.
// `scale` is the loss scale c (> 0) in normalised units.
void RobustifyResidual(FitLoss loss, double scale, double* residual, FitJacobianRow* jacobian);

// rho(r^2) for one residual.
double RobustLoss(FitLoss loss, double scale, double residual);

}  // namespace sq
