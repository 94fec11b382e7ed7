// The support function of a superquadric and the support-plane constraint of sq-fit
// (FitOptions::support.plane): an object standing on a table must not reach below it.
//
// For a unit direction u in the object frame, the farthest surface point along u is
//   h(u) = max_{p on surface} u . p
//        = ( (|a1 u1|^(2/(2-e2)) + |a2 u2|^(2/(2-e2)))^((2-e2)/(2-e1)) + |a3 u3|^(2/(2-e1)) )^((2-e1)/2),
// the superquadric's polar dual (the dual of the norm with exponents 2/e is the norm with the
// conjugate exponents 2/(2-e), applied to the scaled direction (a1 u1, a2 u2, a3 u3)). The lowest
// point of a posed superquadric above a plane n . p + d is then n . c - h(R^T n) + d.
#pragma once

#include <Eigen/Core>

#include "sq/core/plane.h"
#include "sq/core/superquadric.h"
#include "sq/fit/fit_cost.h"

namespace sq {

// h(u) for sizes a (> 0), exponents e in (0, 2) and any direction u (not necessarily unit: h is
// positively homogeneous of degree 1 in u).
double SupportFunction(const Vector3d& size, const Eigen::Vector2d& epsilon, const Vector3d& u);

// h and its partial derivatives with respect to the sizes, the exponents and u.
struct SupportGradient {
  double value = 0.0;
  Vector3d d_size = Vector3d::Zero();
  Eigen::Vector2d d_epsilon = Eigen::Vector2d::Zero();
  Vector3d d_direction = Vector3d::Zero();
};
SupportGradient SupportFunctionGradient(const Vector3d& size, const Eigen::Vector2d& epsilon, const Vector3d& u);

// The signed height of the superquadric's lowest point above `plane`: n . c - h(R^T n) + d
// (negative when it reaches below).
double LowestPointHeight(const Superquadric& s, const Plane& plane);

// The same for the fit parameter vector x (fit_cost.h), with its gradient dg/dx when asked.
double LowestPointHeight(const FitVector& x, const Plane& plane, FitJacobianRow* gradient);

}  // namespace sq
