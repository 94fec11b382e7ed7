#include "sq/core/plane.h"

namespace sq {

Expected<Plane> PlaneFromCoefficients(const Eigen::Vector4d& abcd) {
  if (!abcd.allFinite()) return InvalidInput("plane: expected 4 finite numbers a, b, c, d");
  const double n = abcd.head<3>().norm();
  if (n < 1e-12) return InvalidInput("plane: the normal (a, b, c) is zero");
  return Plane{abcd.head<3>() / n, abcd[3] / n};
}

}  // namespace sq
