// Grasps on a multi-superquadric model (sq-fit --parts): the hand may take any part narrow enough
// for its aperture, and every other part is an obstacle for that grasp (GraspOptions::obstacles:
// the palm and every sampled point of H stay outside it). Root frame, as in grasp.h.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sq/grasp/grasp.h"

namespace sq {

struct PartsGraspResult {
  // The candidates of every graspable part (part order, then hand order), `best` over all of them.
  GraspResult result;
  std::vector<int> candidate_part;  // per candidate in result.grasps: its index into the parts
  // Per candidate: its part's width along the palm normal (what the fingers close on) [m].
  std::vector<double> candidate_width_m;
  // Indices of the parts offered to the hand: within the aperture and accepted by ComputeGrasps
  // (a part whose centre is below the table or far outside every workspace is not offered; the
  // message names it).
  std::vector<int> graspable;
};

// Candidates for each part within the aperture, options.hand.aperture_m (> 0 here): a part is
// offered to the hand when its smallest width, twice its smallest semi-axis, is at most that
// (ComputeGrasps on that part, the other parts added to options.obstacles). Chosen by
// ComputeGrasps's rules: feasible first, then reachable, then a hand that closes across a width
// of the part within the aperture (the part's extent along the palm normal: a part narrow on one
// axis may still be taken across its wide one), then the lowest Ipopt objective (the mean surface
// term plus the centring term: Eq. 3's cost carries the part's volume a1 a2 a3, which would
// favour the smallest part regardless of the fit). kInvalidArgument for an aperture of 0 (no
// aperture); kInfeasible when no part is within the aperture or no candidate is feasible;
// ComputeGrasps's kInvalidInput when it rejects every part within the aperture.
PartsGraspResult ComputePartsGrasps(const std::vector<Superquadric>& parts_root, const std::optional<Plane>& table_root,
                                    const RobotDescription& robot, const std::vector<std::string>& hands,
                                    const GraspOptions& options);

// GraspResultToJson with a "part" index and "part_width_m" in every candidate, the model's "parts" (input frame)
// and "superquadric" = the chosen candidate's part (the first graspable one when none is chosen).
nlohmann::json PartsGraspResultToJson(const PartsGraspResult& result, const std::vector<Superquadric>& parts_input,
                                      const std::optional<Plane>& table_input, const Isometry3d& root_from_input);

}  // namespace sq
