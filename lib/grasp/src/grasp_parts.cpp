#include "sq/grasp/grasp_parts.h"

#include <chrono>
#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "sq/io/json_io.h"
#include "grasp_internal.h"

namespace sq {

PartsGraspResult ComputePartsGrasps(const std::vector<Superquadric>& parts, const std::optional<Plane>& table_root,
                                    const RobotDescription& robot, const std::vector<std::string>& hands,
                                    const GraspOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  PartsGraspResult out;
  GraspResult& r = out.result;
  auto finish = [&]() {
    r.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return out;
  };
  const double aperture_m = options.hand.aperture_m;
  if (!(aperture_m > 0.0) || !std::isfinite(aperture_m)) {
    r.status = InvalidArgument("hand.aperture_m must be > 0 for a multi-part model");
    r.message = r.status.message();
    return finish();
  }
  if (parts.empty()) {
    r.status = InvalidInput("the model has no parts");
    r.message = r.status.message();
    return finish();
  }
  for (int p = 0; p < static_cast<int>(parts.size()); ++p)
    if (2.0 * parts[p].size.minCoeff() <= aperture_m) out.graspable.push_back(p);
  if (out.graspable.empty()) {
    r.status = Infeasible("no part is narrow enough for the hand: every part's smallest width exceeds the aperture " +
                          std::to_string(aperture_m) + " m");
    r.message = r.status.message();
    return finish();
  }
  // A part that ComputeGrasps rejects as input (its centre below the table, outside every hand's
  // workspace) is not offered, but stays an obstacle; bad options, or every part rejected, end
  // the request with that status.
  std::vector<int> offered;
  Status first_rejection;
  std::string skipped;
  for (int p : out.graspable) {
    GraspOptions o = options;
    for (int q = 0; q < static_cast<int>(parts.size()); ++q)
      if (q != p) o.obstacles.push_back(parts[q]);
    GraspResult one = ComputeGrasps(parts[p], table_root, robot, hands, o);
    if (!one.status.ok() && one.status.code() != StatusCode::kInfeasible) {
      const Status st = one.status.WithContext("part " + std::to_string(p));
      if (one.status.code() != StatusCode::kInvalidInput) {
        r.status = st;
        r.message = st.message();
        r.grasps.clear();
        out.candidate_part.clear();
        out.candidate_width_m.clear();
        return finish();
      }
      if (first_rejection.ok()) first_rejection = st;
      skipped += (skipped.empty() ? "" : "; ") + st.message();
      continue;
    }
    offered.push_back(p);
    const std::vector<Vector3d> surface = SampleSurfaceUniform(parts[p], 2000, 1);
    for (auto& g : one.grasps) {
      // The part's extent along the palm normal, from the palm towards H's centre.
      Vector3d n = g.hand_ellipsoid.center - g.root_from_hand.translation();
      n = n.norm() > 1e-9 ? Vector3d(n.normalized()) : Vector3d(g.root_from_hand.linear().col(2));
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (const Vector3d& q : surface) {
        lo = std::min(lo, n.dot(q));
        hi = std::max(hi, n.dot(q));
      }
      out.candidate_width_m.push_back(hi - lo);
      r.grasps.push_back(std::move(g));
      out.candidate_part.push_back(p);
    }
  }
  out.graspable = offered;
  if (offered.empty()) {
    r.status = first_rejection;
    r.message = first_rejection.message();
    return finish();
  }
  auto rank = [&](int i) {
    const auto& g = r.grasps[i];
    const bool reachable = (g.reach && g.reach->reachable) || !options.reachability.check;
    const bool fits = out.candidate_width_m[i] <= aperture_m;
    return std::make_tuple(g.feasible ? 0 : 1, reachable ? 0 : 1, fits ? 0 : 1, g.objective);
  };
  grasp_internal::ChooseBest(&r, rank, options.reachability.check,
                             "no feasible grasp on any part within the aperture (palm outside the part, hand clear "
                             "of the other parts and above the table, approach cones, workspace)");
  if (!skipped.empty()) r.message += (r.message.empty() ? "" : "; ") + std::string("parts not offered: ") + skipped;
  return finish();
}

nlohmann::json PartsGraspResultToJson(const PartsGraspResult& r, const std::vector<Superquadric>& parts_input,
                                      const std::optional<Plane>& table_input, const Isometry3d& root_from_input) {
  int shown = r.result.best >= 0 ? r.candidate_part[r.result.best] : (r.graspable.empty() ? 0 : r.graspable[0]);
  nlohmann::json doc = GraspResultToJson(r.result, parts_input.at(shown), table_input, root_from_input);
  for (std::size_t i = 0; i < r.candidate_part.size(); ++i) {
    doc["grasps"][i]["part"] = r.candidate_part[i];
    if (i < r.candidate_width_m.size()) doc["grasps"][i]["part_width_m"] = r.candidate_width_m[i];
  }
  nlohmann::json list = nlohmann::json::array();
  for (std::size_t p = 0; p < parts_input.size(); ++p) {
    bool graspable = false;
    for (int g : r.graspable) graspable = graspable || g == static_cast<int>(p);
    list.push_back({{"superquadric", SuperquadricToJson(parts_input[p])}, {"graspable", graspable}});
  }
  doc["parts"] = list;
  doc["part"] = r.result.best >= 0 ? nlohmann::json(shown) : nlohmann::json(nullptr);
  return doc;
}

}  // namespace sq
