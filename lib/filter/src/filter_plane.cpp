// Step 4: the support plane. RANSAC (pcl::SACSegmentation, least-squares refit on the inliers)
// proposes up to plane_candidates planes, each on the points the previous ones left; each is
// oriented (h(p) = n . p + d > 0 on the objects' side, docs/design.md) and judged by what lies
// around it. The support plane is the one things stand on: a wall, a far floor or an object's
// face is the largest plane of many clouds, but nothing stands on a wall, and an object's face
// has the rest of its object behind it.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <unordered_map>
#include <unordered_set>

#include <Eigen/Geometry>
#include <pcl/ModelCoefficients.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include "filter_pcl.h"
#include "sq/filter/filter.h"

namespace sq {
namespace {

// The rule's constants (docs/sq-filter.md, "Which plane is the table").
constexpr double kCell = 0.02;            // grid cell of the footprints and of the object blobs [m]
constexpr double kReach = 0.5;            // objects stand at most this high; "below" counts this deep [m]
constexpr double kTouch = 0.02;           // a blob whose lowest point is within band + this stands on the plane [m]
constexpr double kMaxObjectSize = 0.5;    // a blob larger than this is not an object (a wall, the floor) [m]
constexpr double kMaxBelowShare = 0.03;   // points behind the plane, within its footprint, per inlier
constexpr double kMinTableSize = 0.15;    // a smaller plane is an object's face [m]
constexpr double kSizeOverObject = 0.8;   // least ratio of the plane's size to the largest blob standing on it
constexpr double kBarePlaneSize = 0.5;    // a plane this large with nothing on it is still a table [m]

struct Key {
  long long a, b, c;
  bool operator==(const Key& o) const { return a == o.a && b == o.b && c == o.c; }
};
struct KeyHash {
  std::size_t operator()(const Key& k) const {
    return static_cast<std::size_t>(k.a * 73856093LL ^ k.b * 19349663LL ^ k.c * 83492791LL);
  }
};
Key CellOf(const Eigen::Vector3d& q) {
  return {static_cast<long long>(std::floor(q.x() / kCell)), static_cast<long long>(std::floor(q.y() / kCell)),
          static_cast<long long>(std::floor(q.z() / kCell))};
}

// Orientation of a plane. A single view sees the table from above (nobody sees a table top from
// below it), so the sensor is on the objects' side; without a known sensor position the objects
// themselves tell, because the points near the plane but off it are mostly on top of it.
Plane Orient(const Plane& plane, const PointCloud& cloud, const FilterOptions& o) {
  if (o.up.squaredNorm() > 0.0) return plane.normal.dot(o.up) >= 0.0 ? plane : plane.Flipped();
  if (o.table_side == TableSide::kClusters) {
    std::size_t above = 0, below = 0;
    for (const auto& p : cloud.points) {
      const double h = plane.SignedDistance(p);
      if (std::abs(h) <= o.plane_distance_m || std::abs(h) > o.cluster_side_band_m) continue;
      (h > 0.0 ? above : below)++;
    }
    if (above != below) return above > below ? plane : plane.Flipped();
    // A tie (nothing off the plane): fall back to the viewpoint.
  }
  return plane.SignedDistance(o.viewpoint) >= 0.0 ? plane : plane.Flipped();
}

struct Candidate {
  Plane plane;
  std::vector<std::size_t> inliers;  // |h| <= plane_distance_m over the whole cloud, ascending
};

// Up to o.plane_candidates planes by RANSAC, each on what the previous ones left, each holding at
// least `needed` points.
std::vector<Candidate> FindCandidates(const PointCloud& cloud, const FilterOptions& o, std::size_t needed,
                                      std::size_t* best_rejected) {
  const auto pcl_cloud = filter_internal::ToPclXyz(cloud);
  auto remaining = pcl::make_shared<pcl::Indices>(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) (*remaining)[i] = static_cast<pcl::index_t>(i);
  std::vector<Candidate> out;
  *best_rejected = 0;
  while (static_cast<int>(out.size()) < o.plane_candidates && remaining->size() >= std::max<std::size_t>(needed, 3)) {
    pcl::SACSegmentation<pcl::PointXYZ> seg;
    seg.setInputCloud(pcl_cloud);
    seg.setIndices(remaining);
    seg.setMethodType(pcl::SAC_RANSAC);
    seg.setDistanceThreshold(o.plane_distance_m);
    seg.setMaxIterations(o.plane_max_iterations);
    seg.setOptimizeCoefficients(true);
    if (o.up.squaredNorm() > 0.0) {
      seg.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);  // normal within eps of the axis
      seg.setAxis(o.up.normalized().cast<float>());
      seg.setEpsAngle(o.up_max_angle_rad);
    } else {
      seg.setModelType(pcl::SACMODEL_PLANE);
    }
    pcl::PointIndices inliers;
    pcl::ModelCoefficients coefficients;
    seg.segment(inliers, coefficients);
    if (coefficients.values.size() != 4 || inliers.indices.size() < std::max<std::size_t>(needed, 3)) {
      *best_rejected = std::max(*best_rejected, inliers.indices.size());
      break;
    }
    const auto& c = coefficients.values;
    auto plane = PlaneFromCoefficients(Eigen::Vector4d(c[0], c[1], c[2], c[3]));
    if (!plane.ok()) break;
    Candidate cand{Orient(*plane, cloud, o), {}};
    // The refit moves the plane: its inliers are recounted on the remaining points.
    pcl::Indices rest;
    for (auto i : *remaining) {
      if (std::abs(cand.plane.SignedDistance(cloud.points[i])) <= o.plane_distance_m)
        cand.inliers.push_back(static_cast<std::size_t>(i));
      else
        rest.push_back(i);
    }
    if (cand.inliers.size() < std::max<std::size_t>(needed, 3)) break;
    *remaining = std::move(rest);
    out.push_back(std::move(cand));
  }
  return out;
}

// An in-plane 2D cell index of a point (the plane's own axes).
struct PlaneFrame {
  Eigen::Vector3d u, v;
  explicit PlaneFrame(const Plane& p) : u(p.normal.unitOrthogonal()), v(p.normal.cross(u)) {}
  Key Cell2(const Eigen::Vector3d& q) const {
    return {static_cast<long long>(std::floor(u.dot(q) / kCell)), static_cast<long long>(std::floor(v.dot(q) / kCell)), 0};
  }
};

// Judges one candidate (fills everything but `chosen`). `in_plane[i]` marks the points of every
// candidate, which make no blob; `not_behind[i]` the points not counted behind it. `*face` says
// the verdict names an object's face.
PlaneCandidateReport Judge(const PointCloud& cloud, const Candidate& cand, const std::vector<char>& in_plane,
                           const std::vector<char>& not_behind, const FilterOptions& o, bool* face) {
  PlaneCandidateReport r;
  r.plane = cand.plane;
  r.inliers = cand.inliers.size();
  const PlaneFrame frame(cand.plane);
  std::unordered_set<Key, KeyHash> footprint;
  double sum_h2 = 0.0;
  for (auto i : cand.inliers) {
    footprint.insert(frame.Cell2(cloud.points[i]));
    const double h = cand.plane.SignedDistance(cloud.points[i]);
    sum_h2 += h * h;
  }
  r.noise_m = std::sqrt(sum_h2 / static_cast<double>(std::max<std::size_t>(1, cand.inliers.size())));
  r.size_m = std::sqrt(static_cast<double>(footprint.size())) * kCell;
  // Near the footprint: within 3 cells (objects hide the table under and behind them).
  auto near_footprint = [&](const Eigen::Vector3d& q) {
    const Key k = frame.Cell2(q);
    for (long long da = -3; da <= 3; ++da)
      for (long long db = -3; db <= 3; ++db)
        if (footprint.count({k.a + da, k.b + db, 0})) return true;
    return false;
  };
  // Blobs: what is off every candidate plane, above this one within reach, near its footprint,
  // connected through 2 cm cells.
  std::unordered_map<Key, std::size_t, KeyHash> cell_points;
  std::unordered_map<Key, double, KeyHash> cell_low;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const double h = cand.plane.SignedDistance(cloud.points[i]);
    if (h < -o.plane_distance_m && h >= -kReach && !not_behind[i] && footprint.count(frame.Cell2(cloud.points[i])))
      ++r.below;
    if (in_plane[i] || h <= o.plane_distance_m || h > kReach) continue;
    const Key k = CellOf(cloud.points[i]);
    ++cell_points[k];
    auto [it, fresh] = cell_low.emplace(k, h);
    if (!fresh) it->second = std::min(it->second, h);
  }
  const std::size_t min_blob = o.cluster_min_points;  // smaller blobs are noise, as smaller clusters are
  std::unordered_set<Key, KeyHash> seen;
  for (const auto& [start, unused] : cell_points) {
    if (!seen.insert(start).second) continue;
    std::vector<Key> stack{start};
    std::size_t count = 0;
    double low = kReach;
    Key lo = start, hi = start;
    bool near = false;
    while (!stack.empty()) {
      const Key k = stack.back();
      stack.pop_back();
      count += cell_points[k];
      low = std::min(low, cell_low[k]);
      lo = {std::min(lo.a, k.a), std::min(lo.b, k.b), std::min(lo.c, k.c)};
      hi = {std::max(hi.a, k.a), std::max(hi.b, k.b), std::max(hi.c, k.c)};
      near = near || near_footprint(Eigen::Vector3d((k.a + 0.5) * kCell, (k.b + 0.5) * kCell, (k.c + 0.5) * kCell));
      for (long long da = -1; da <= 1; ++da)
        for (long long db = -1; db <= 1; ++db)
          for (long long dc = -1; dc <= 1; ++dc) {
            const Key n{k.a + da, k.b + db, k.c + dc};
            if (cell_points.count(n) && seen.insert(n).second) stack.push_back(n);
          }
    }
    if (count < min_blob || !near || low > o.plane_distance_m + kTouch) continue;
    const double size = (std::max({hi.a - lo.a, hi.b - lo.b, hi.c - lo.c}) + 1) * kCell;
    r.largest_object_m = std::max(r.largest_object_m, size);
    if (size <= kMaxObjectSize) r.object_points += count;
  }
  // The verdict.
  std::ostringstream why;
  *face = true;
  if (r.below > kMaxBelowShare * static_cast<double>(r.inliers))
    why << r.below << " points lie behind it (an object's face)";
  else if (r.size_m < kMinTableSize)
    why << "it is a patch of " << r.size_m << " m (an object's face; a table is at least " << kMinTableSize << " m)";
  else if (r.object_points == 0 && r.size_m < kBarePlaneSize)
    why << "nothing stands on it", *face = false;
  else if (r.size_m < kSizeOverObject * r.largest_object_m)
    why << "it is smaller than what stands on it (" << r.size_m << " m vs " << r.largest_object_m
        << " m: an object's face)";
  else if (o.up.squaredNorm() == 0.0 && o.table_side == TableSide::kViewpoint &&
           cand.plane.SignedDistance(o.viewpoint) <= 0.0)
    why << "the sensor is behind it", *face = false;
  else
    *face = false;
  r.support = why.str().empty();
  r.verdict = r.support ? "support" : why.str();
  return r;
}

}  // namespace

Expected<PlaneDetection> DetectSupportPlane(const PointCloud& cloud, const FilterOptions& o,
                                            std::vector<PlaneCandidateReport>* reports) {
  if (cloud.size() < 3) return Infeasible("plane: fewer than 3 points reach the plane step");
  const auto needed = static_cast<std::size_t>(std::ceil(o.plane_min_inlier_fraction * cloud.size()));
  std::size_t best_rejected = 0;
  const std::vector<Candidate> candidates = FindCandidates(cloud, o, needed, &best_rejected);
  const std::string where = (o.up.squaredNorm() > 0.0 ? " with its normal near the given up direction" : "");
  if (candidates.empty())
    return Infeasible("plane: no plane holds " + std::to_string(needed) + " of the " + std::to_string(cloud.size()) +
                      " points within " + std::to_string(o.plane_distance_m) + " m (best: " +
                      std::to_string(best_rejected) + " points)" + where);

  // Two judgements. The first counts no candidate's points behind another. A candidate judged an
  // object's face is part of an object, so the second counts its points behind the others: the
  // largest plane of a big box on a small table is the box's face, and the box's other visible
  // faces, candidates too, only show up behind it the second time. (Not as blobs standing on the
  // others: a box's other faces would stand on its largest face, 1302 points on an 18 cm face.)
  std::vector<char> in_plane(cloud.size(), 0);
  for (const auto& c : candidates)
    for (auto i : c.inliers) in_plane[i] = 1;
  std::vector<char> not_behind = in_plane, face(candidates.size(), 0);
  std::vector<PlaneCandidateReport> first;
  std::size_t faces = 0;
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    bool is_face = false;
    first.push_back(Judge(cloud, candidates[k], in_plane, in_plane, o, &is_face));
    face[k] = is_face;
    faces += is_face;
    if (is_face)
      for (auto i : candidates[k].inliers) not_behind[i] = 0;
  }
  PlaneDetection out;
  int best = -1;
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    if (faces == static_cast<std::size_t>(face[k])) {
      out.candidates.push_back(first[k]);  // no other face: the second judgement is the first
    } else {
      bool is_face = false;
      std::vector<char> own = not_behind;  // a candidate's own points are never behind it
      for (auto i : candidates[k].inliers) own[i] = 1;
      out.candidates.push_back(Judge(cloud, candidates[k], in_plane, own, o, &is_face));
    }
    const auto& r = out.candidates.back();
    if (!r.support) continue;
    // The most object points standing on it; then the most inliers.
    if (best < 0 || r.object_points > out.candidates[best].object_points ||
        (r.object_points == out.candidates[best].object_points && r.inliers > out.candidates[best].inliers))
      best = static_cast<int>(k);
  }
  if (reports) *reports = out.candidates;
  if (best < 0) {
    std::ostringstream s;
    s << "plane: no support plane among " << candidates.size() << " plane" << (candidates.size() > 1 ? "s" : "")
      << " (a table holds objects and hides what is behind it):";
    for (std::size_t k = 0; k < out.candidates.size(); ++k)
      s << (k ? ";" : "") << " plane " << k << " (" << out.candidates[k].inliers << " points): "
        << out.candidates[k].verdict;
    return Infeasible(s.str());
  }
  out.candidates[best].chosen = true;
  if (reports) (*reports)[best].chosen = true;
  out.plane = candidates[best].plane;
  out.noise_m = out.candidates[best].noise_m;
  // The other candidates larger than any object (walls, the floor) go too: no object is made of
  // them, and they would cost every later neighbour search.
  std::vector<char> other_plane(cloud.size(), 0);
  for (std::size_t k = 0; k < candidates.size(); ++k)
    if (static_cast<int>(k) != best && out.candidates[k].size_m > kMaxObjectSize)
      for (auto i : candidates[k].inliers) other_plane[i] = 1;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const double h = out.plane.SignedDistance(cloud.points[i]);
    if (std::abs(h) <= o.plane_distance_m) {
      out.inliers.push_back(i);
    } else if (other_plane[i]) {
      ++out.other_planes_removed;
    } else if (h > 0.0 || !o.plane_remove_below) {
      out.kept.push_back(i);
    }
  }
  return out;
}

}  // namespace sq
