// Private to the score files (score.cpp, score_parts.cpp).
#pragma once

#include <cstddef>
#include <functional>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

#include "sq/eval/score.h"

namespace sq::score_internal {

// The mean of `v`, 0 when it is empty (a Chamfer side without points).
inline double Mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

// The palm normal: from the palm towards the hand ellipsoid's centre, which the hand model places in
// front of the palm (method.md section 4); the hand frame's z axis when the two coincide.
Vector3d PalmNormal(const HandPose& hand);

// Where a candidate's width is measured and what it is held against: the hand's closing axis and
// span when the candidate carries them (within its grip box when it carries one: where the digits
// close), else the palm normal and the options' aperture.
struct ClosingDirection {
  bool closing = false;     // along the hand's closing axis (else the palm normal)
  Vector3d axis;            // unit
  double aperture_m = 0.0;  // the limit of the width
  const GripBox* grip = nullptr;  // the samples count within its cross-section only; nullptr: all count
};

// `palm_normal` unit; `hand` must outlive the result (its grip box is pointed to).
ClosingDirection ClosingDirectionOf(const HandPose& hand, const Vector3d& palm_normal, double aperture_m);

// The extent along c.axis of the samples that `keep` accepts (by index; every sample when empty)
// and that lie within c.grip's cross-section; nullopt when none does.
std::optional<double> WidthAlong(const std::vector<Vector3d>& surface, const ClosingDirection& c,
                                 const std::function<bool(std::size_t)>& keep = {});

// The width check's reason: "<subject> is W mm wide along the closing axis within the grip box,
// span A mm" (or "closing axis, span A mm", "palm normal, aperture A mm").
std::string WidthReason(const std::string& subject, double width_m, const ClosingDirection& c);

}  // namespace sq::score_internal
