#include "sq/fit/parts.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <utility>

#include <Eigen/Eigenvalues>

#include "sq/fit/fit.h"
#include "sq/metrics/metrics.h"
#include "sq/io/json_io.h"

namespace sq {
namespace {

std::vector<Eigen::Vector3d> PointsAt(const PointCloud& cloud, const std::vector<std::size_t>& idx) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(idx.size());
  for (std::size_t i : idx) out.push_back(cloud.points[i]);
  return out;
}

// Recursive binary split by the plane through the centroid normal to the main principal axis.
void Split(const PointCloud& cloud, const std::vector<std::size_t>& idx, int depth, const PartsOptions& o,
           std::vector<std::vector<std::size_t>>* leaves) {
  if (depth >= o.max_depth || idx.size() < 2 * o.min_points_per_part) {
    leaves->push_back(idx);
    return;
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i : idx) mean += cloud.points[i];
  mean /= static_cast<double>(idx.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t i : idx) {
    const Eigen::Vector3d d = cloud.points[i] - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d axis = eig.eigenvectors().col(2);  // largest eigenvalue
  std::vector<std::size_t> a, b;
  for (std::size_t i : idx) ((cloud.points[i] - mean).dot(axis) < 0 ? a : b).push_back(i);
  // A half that the fitter cannot take (a flat patch of a box side) stays with its sibling.
  if (a.size() < o.min_points_per_part || b.size() < o.min_points_per_part ||
      !ValidateFitCloud(PointsAt(cloud, a)).ok() || !ValidateFitCloud(PointsAt(cloud, b)).ok()) {
    leaves->push_back(idx);
    return;
  }
  Split(cloud, a, depth + 1, o, leaves);
  Split(cloud, b, depth + 1, o, leaves);
}

// Leaf adjacency: leaves i and j touch when their closest points are within `touch`. One kd-tree
// per leaf, queried with the points of every later leaf. Merged parts need no new search: the
// closest distance between two unions of leaves is the least over their leaf pairs.
std::vector<std::vector<bool>> LeafAdjacency(const PointCloud& cloud, const std::vector<std::vector<std::size_t>>& leaves,
                                             double touch) {
  const std::size_t n = leaves.size();
  std::vector<std::vector<bool>> adjacent(n, std::vector<bool>(n, false));
  for (std::size_t i = 0; i + 1 < n; ++i) {
    std::vector<Eigen::Vector3d> later;
    std::vector<std::size_t> owner;
    for (std::size_t j = i + 1; j < n; ++j)
      for (std::size_t k : leaves[j]) {
        later.push_back(cloud.points[k]);
        owner.push_back(j);
      }
    const auto d = NearestNeighbourDistances(PointsAt(cloud, leaves[i]), later);
    for (std::size_t q = 0; q < d.size(); ++q)
      if (d[q] <= touch) adjacent[i][owner[q]] = adjacent[owner[q]][i] = true;
  }
  return adjacent;
}

}  // namespace

double MeanRadialDistance(const Superquadric& m, const std::vector<Eigen::Vector3d>& points) {
  if (points.empty()) return 0.0;
  double sum = 0.0;
  for (const auto& p : points) sum += RadialDistance(m.size, m.epsilon, m.ObjectFromWorld(p));
  return sum / static_cast<double>(points.size());
}

Expected<PartsResult> FitParts(const PointCloud& cloud, const PartFitter& fitter, const PartsOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  if (o.max_depth < 0 || o.max_depth > 5) return InvalidArgument("parts: max_depth must be in 0..5");
  if (o.min_points_per_part < 11) return InvalidArgument("parts: min_points_per_part must be >= 11");
  if (!(o.adjacency > 0.0 && o.adjacency <= 1.0)) return InvalidArgument("parts: adjacency must be in (0, 1]");
  if (cloud.size() < 11) return InvalidInput("parts: fewer than 11 points");

  PartsResult result;
  std::vector<std::size_t> all(cloud.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  std::vector<std::vector<std::size_t>> leaves;
  Split(cloud, all, 0, o, &leaves);
  result.leaves = static_cast<int>(leaves.size());

  Eigen::Vector3d lo = cloud.points[0], hi = cloud.points[0];
  for (const auto& p : cloud.points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double touch = o.adjacency * (hi - lo).maxCoeff();
  const auto leaf_adjacent = LeafAdjacency(cloud, leaves, touch);

  auto fit_part = [&](const std::vector<std::size_t>& idx) -> Expected<SuperquadricPart> {
    ++result.fits;
    auto model = fitter(cloud.Select(idx));
    if (!model.ok()) return model.status();
    SuperquadricPart part;
    part.model = *model;
    part.point_indices = idx;
    part.mean_distance_m = MeanRadialDistance(*model, PointsAt(cloud, idx));
    return part;
  };

  // Every part carries an id; the fit of a neighbouring pair's union is cached by the two ids, so
  // each round refits only the pairs that involve the part merged last.
  struct Candidate {
    bool adjacent = false;
    bool fitted = false;
    SuperquadricPart merged;
  };
  std::vector<SuperquadricPart> parts;
  std::vector<int> ids;
  std::vector<std::vector<std::size_t>> members;  // per part, the leaves it is made of
  int next_id = 0;
  for (std::size_t l = 0; l < leaves.size(); ++l) {
    auto part = fit_part(leaves[l]);
    if (!part.ok()) return part.status();
    parts.push_back(std::move(part).value());
    ids.push_back(next_id++);
    members.push_back({l});
  }
  auto parts_adjacent = [&](std::size_t i, std::size_t j) {
    for (std::size_t a : members[i])
      for (std::size_t b : members[j])
        if (leaf_adjacent[a][b]) return true;
    return false;
  };
  std::map<std::pair<int, int>, Candidate> cache;
  auto candidate = [&](std::size_t i, std::size_t j) -> Candidate& {
    const auto key = std::minmax(ids[i], ids[j]);
    auto it = cache.find(key);
    if (it != cache.end()) return it->second;
    Candidate c;
    c.adjacent = parts_adjacent(i, j);
    if (c.adjacent) {
      std::vector<std::size_t> idx = parts[i].point_indices;
      idx.insert(idx.end(), parts[j].point_indices.begin(), parts[j].point_indices.end());
      std::sort(idx.begin(), idx.end());
      auto merged = fit_part(idx);
      c.fitted = merged.ok();
      if (c.fitted) c.merged = std::move(merged).value();
    }
    return cache.emplace(key, std::move(c)).first->second;
  };

  // Greedy merging: among neighbouring pairs, take the merge whose union fits best relative to the
  // allowance; repeat until no pair qualifies.
  while (parts.size() > 1) {
    double best_score = std::numeric_limits<double>::infinity();
    std::size_t best_i = 0, best_j = 0;
    for (std::size_t i = 0; i < parts.size(); ++i) {
      for (std::size_t j = i + 1; j < parts.size(); ++j) {
        const Candidate& c = candidate(i, j);
        if (!c.adjacent || !c.fitted) continue;
        const double allowance = std::max(parts[i].mean_distance_m, parts[j].mean_distance_m) * (1.0 + o.merge_tolerance) +
                                 o.merge_slack_m;
        const double score = c.merged.mean_distance_m / allowance;
        if (score <= 1.0 && score < best_score) {
          best_score = score;
          best_i = i;
          best_j = j;
        }
      }
    }
    if (!std::isfinite(best_score)) break;
    parts[best_i] = candidate(best_i, best_j).merged;
    ids[best_i] = next_id++;
    members[best_i].insert(members[best_i].end(), members[best_j].begin(), members[best_j].end());
    parts.erase(parts.begin() + static_cast<std::ptrdiff_t>(best_j));
    ids.erase(ids.begin() + static_cast<std::ptrdiff_t>(best_j));
    members.erase(members.begin() + static_cast<std::ptrdiff_t>(best_j));
    ++result.merges;
  }
  std::stable_sort(parts.begin(), parts.end(), [](const SuperquadricPart& a, const SuperquadricPart& b) {
    return a.point_indices.size() > b.point_indices.size();
  });
  result.parts = std::move(parts);
  result.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

PartFitter PartFitterFor(const FitOptions& whole) {
  // A part is not the whole object: its points are no cap facing the sensor (an L-shaped pair of
  // boxes sampled all round: centre 4.5 mm off with the estimate), and it need not reach the table
  // the object stands on (YCB scissors with the two-sided plane penalty: their parts merge into one,
  // 8.7 mm, against 3 parts at 4.0 mm with the one-sided penalty; eval_batch_parts_test.cpp).
  FitOptions options = whole;
  options.coverage.estimate = false;
  options.support.touch = false;
  return [options](const PointCloud& cloud) -> Expected<Superquadric> {
    auto fit = FitSuperquadric(cloud, options);
    if (!fit.ok()) return fit.status();
    return fit->superquadric;
  };
}

nlohmann::json SuperquadricPart::ToJson() const {
  return {{"superquadric", SuperquadricToJson(model)},
          {"points", point_indices.size()},
          {"mean_distance_m", mean_distance_m}};
}

nlohmann::json PartsResult::ToJson() const {
  return {{"count", parts.size()}, {"leaves", leaves}, {"merges", merges}, {"fits", fits}, {"time_ms", time_ms}};
}

}  // namespace sq
