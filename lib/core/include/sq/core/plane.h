// A support plane h(p) = n . p + d with a unit normal n pointing to the side where objects stand:
// h(p) > 0 above the table (docs/design.md, "A support plane").
#pragma once

#include <Eigen/Core>

#include "sq/core/status.h"

namespace sq {

struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit
  double offset = 0.0;                                // d [m]

  double SignedDistance(const Eigen::Vector3d& p) const { return normal.dot(p) + offset; }
  Eigen::Vector4d Coefficients() const { return {normal.x(), normal.y(), normal.z(), offset}; }
  // The same plane with the normal reversed.
  Plane Flipped() const { return {-normal, -offset}; }
};

// From (a, b, c, d), normalised so that |(a, b, c)| = 1. kInvalidInput when the normal is zero or
// a coefficient is not finite.
Expected<Plane> PlaneFromCoefficients(const Eigen::Vector4d& abcd);

}  // namespace sq
