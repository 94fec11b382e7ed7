// Private to the grasp files (grasp.cpp, grasp_parts.cpp).
#pragma once

#include <string>

#include "sq/core/status.h"
#include "sq/grasp/grasp.h"

namespace sq::grasp_internal {

// Sets r->best to the feasible grasp of least rank(i) (the first among equals). None feasible:
// r->status is Infeasible(none_feasible); with check_reach and the best not reachable, r->message
// says so.
template <typename Rank>
void ChooseBest(GraspResult* r, const Rank& rank, bool check_reach, const std::string& none_feasible) {
  for (int i = 0; i < static_cast<int>(r->grasps.size()); ++i)
    if (r->grasps[i].feasible && (r->best < 0 || rank(i) < rank(r->best))) r->best = i;
  if (r->best < 0) {
    r->status = Infeasible(none_feasible);
    r->message = r->status.message();
  } else if (check_reach && !(r->grasps[r->best].reach && r->grasps[r->best].reach->reachable)) {
    r->message = "the best feasible grasp is not reachable by the arm (IK residuals above the thresholds)";
  }
}

}  // namespace sq::grasp_internal
