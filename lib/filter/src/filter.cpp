// The fixed chain of sq-filter (the order and its reasons are in sq/filter/filter.h), option validation
// and the report.
#include "sq/filter/filter.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "sq/io/json_io.h"

namespace sq {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

bool AllFinite(const Eigen::Vector3d& v) { return v.allFinite(); }

Status CheckRange(const char* field, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi)) {
    std::ostringstream s;
    s << field << " = " << v << " is out of range [" << lo << ", " << hi << "]";
    return InvalidArgument(s.str());
  }
  return Status::Ok();
}

Status CheckBox(const char* field, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  if ((lo.array().isNaN()).any() || (hi.array().isNaN()).any() || (lo.array() > hi.array()).any())
    return InvalidArgument(std::string(field) + ": every min coordinate must be <= the max one");
  return Status::Ok();
}

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

const char* PlaneModeName(PlaneMode m) {
  switch (m) {
    case PlaneMode::kOff: return "off";
    case PlaneMode::kOptional: return "optional";
    case PlaneMode::kRequired: return "required";
  }
  return "?";
}
const char* TableSideName(TableSide s) { return s == TableSide::kViewpoint ? "viewpoint" : "clusters"; }
const char* ClusterChoiceName(ClusterChoice c) {
  switch (c) {
    case ClusterChoice::kLargest: return "largest";
    case ClusterChoice::kNearest: return "nearest";
    case ClusterChoice::kInBox: return "box";
  }
  return "?";
}

Status ValidateFilterOptions(const FilterOptions& o) {
  SQ_RETURN_IF_ERROR(CheckBox("crop box", o.crop_min, o.crop_max));
  if (o.voxel_size_m != 0.0) SQ_RETURN_IF_ERROR(CheckRange("voxel_size_m", o.voxel_size_m, 1e-4, 1.0));
  SQ_RETURN_IF_ERROR(CheckRange("density_radius_m", o.density_radius_m, 1e-6, 1.0));
  SQ_RETURN_IF_ERROR(CheckRange("density_min_neighbours", o.density_min_neighbours, 0, 10000));
  SQ_RETURN_IF_ERROR(CheckRange("outlier_mean_k", o.outlier_mean_k, 0, 1000));
  SQ_RETURN_IF_ERROR(CheckRange("outlier_stddev_mul", o.outlier_stddev_mul, 1e-6, 100.0));
  SQ_RETURN_IF_ERROR(CheckRange("plane_distance_m", o.plane_distance_m, 1e-6, 1.0));
  SQ_RETURN_IF_ERROR(CheckRange("plane_max_iterations", o.plane_max_iterations, 1, 1e6));
  SQ_RETURN_IF_ERROR(CheckRange("plane_min_inlier_fraction", o.plane_min_inlier_fraction, 0.0, 1.0));
  SQ_RETURN_IF_ERROR(CheckRange("plane_candidates", o.plane_candidates, 1, 20));
  if (!AllFinite(o.up)) return InvalidArgument("up must be finite");
  SQ_RETURN_IF_ERROR(CheckRange("up_max_angle_rad", o.up_max_angle_rad, 1e-6, M_PI / 2));
  if (!AllFinite(o.viewpoint)) return InvalidArgument("viewpoint must be finite");
  SQ_RETURN_IF_ERROR(CheckRange("cluster_side_band_m", o.cluster_side_band_m, 1e-6, 10.0));
  SQ_RETURN_IF_ERROR(CheckRange("cluster_tolerance_m", o.cluster_tolerance_m, 1e-6, 1.0));
  if (o.cluster_min_points < 1) return InvalidArgument("cluster_min_points must be >= 1");
  if (o.cluster_max_points < o.cluster_min_points)
    return InvalidArgument("cluster_max_points must be >= cluster_min_points");
  if (o.choice == ClusterChoice::kNearest && !AllFinite(o.near_point))
    return InvalidArgument("near_point must be finite");
  if (o.choice == ClusterChoice::kInBox) SQ_RETURN_IF_ERROR(CheckBox("choice box", o.choice_box_min, o.choice_box_max));
  if (o.choice != ClusterChoice::kLargest && !o.cluster)
    return InvalidArgument("choosing a cluster by point or box needs clustering on");
  return Status::Ok();
}

nlohmann::json FilterResult::ToJson() const {
  nlohmann::json j;
  j["steps"] = nlohmann::json::array();
  for (const auto& s : steps)
    j["steps"].push_back({{"name", s.name}, {"enabled", s.enabled}, {"points_in", s.points_in},
                          {"points_out", s.points_out}, {"removed", s.removed()}, {"time_ms", s.time_ms}});
  j["total_time_ms"] = total_time_ms;
  j["plane"] = plane ? ToJsonArray(plane->Coefficients()) : nlohmann::json(nullptr);
  j["plane_inliers"] = plane_inliers;
  j["plane_note"] = plane_note;
  j["plane_candidates"] = nlohmann::json::array();
  for (const auto& c : plane_candidates)
    j["plane_candidates"].push_back({{"plane", ToJsonArray(c.plane.Coefficients())}, {"inliers", c.inliers},
                                     {"noise_m", c.noise_m}, {"size_m", c.size_m}, {"below", c.below},
                                     {"object_points", c.object_points}, {"largest_object_m", c.largest_object_m},
                                     {"support", c.support}, {"chosen", c.chosen}, {"verdict", c.verdict}});
  j["bottom_points"] = bottom_points;
  j["clusters"] = nlohmann::json::array();
  for (const auto& c : clusters) j["clusters"].push_back({{"points", c.size()}, {"centroid", ToJsonArray(Centroid(c))}});
  j["chosen"] = clusters.empty() ? nlohmann::json(nullptr) : nlohmann::json(chosen);
  j["object_points"] = object.size();
  return j;
}

Expected<FilterResult> FilterScene(const PointCloud& input, const FilterOptions& o) {
  SQ_RETURN_IF_ERROR(ValidateFilterOptions(o));
  if (input.empty()) return InvalidInput("the input cloud is empty");
  const auto t_start = Clock::now();
  FilterResult result;
  PointCloud cloud;

  // Runs one step that keeps the indices `step()` returns (an Expected<std::vector<std::size_t>>)
  // of the current cloud; an empty result is bad input, and the message names the step.
  auto keep = [&](const char* name, bool enabled, const std::string& what, auto&& step) -> Status {
    FilterStepReport report{name, enabled, cloud.size(), cloud.size(), 0.0};
    if (enabled) {
      const auto t0 = Clock::now();
      Expected<std::vector<std::size_t>> kept = step();
      if (!kept.ok()) return kept.status().WithContext(name);
      if (kept->size() != cloud.size()) cloud = cloud.Select(*kept);
      report.time_ms = MsSince(t0);
      report.points_out = cloud.size();
    }
    result.steps.push_back(report);
    if (cloud.empty()) return InvalidInput(std::string(name) + " step removed every point (" + what + ")");
    return Status::Ok();
  };
  using Kept = Expected<std::vector<std::size_t>>;

  // 1. finite. The first step copies the input (an organized cloud becomes unorganized).
  {
    const auto t0 = Clock::now();
    cloud = input.Select(FiniteIndices(input));
    result.steps.push_back({"finite", true, input.size(), cloud.size(), MsSince(t0)});
    if (cloud.empty()) return InvalidInput("the input cloud has no finite point");
  }
  // 2. crop
  const bool crop = (o.crop_min.array() > -HUGE_VAL).any() || (o.crop_max.array() < HUGE_VAL).any();
  SQ_RETURN_IF_ERROR(keep("crop", crop,
                          "box [" + Num(o.crop_min.x()) + ", " + Num(o.crop_min.y()) + ", " + Num(o.crop_min.z()) +
                              "] - [" + Num(o.crop_max.x()) + ", " + Num(o.crop_max.y()) + ", " +
                              Num(o.crop_max.z()) + "]",
                          [&] { return Kept(CropBoxIndices(cloud, o.crop_min, o.crop_max)); }));
  // 3. downsample
  SQ_RETURN_IF_ERROR(keep("downsample", o.voxel_size_m > 0.0, "voxel " + Num(o.voxel_size_m) + " m",
                          [&] { return DownsampleIndices(cloud, o.voxel_size_m); }));
  // 4. plane
  PointCloud bottom;  // plane-band points above the table's noise: candidates for the objects' bottoms
  {
    FilterStepReport report{"plane", o.plane_mode != PlaneMode::kOff, cloud.size(), cloud.size(), 0.0};
    if (report.enabled) {
      const auto t0 = Clock::now();
      auto detection = DetectSupportPlane(cloud, o, &result.plane_candidates);
      if (detection.ok()) {
        result.plane = detection->plane;
        result.plane_inliers = detection->inliers.size();
        if (o.plane_keep_bottom) {
          const double noise = std::max(0.002, 3.0 * detection->noise_m);
          std::vector<std::size_t> above_noise;
          for (auto i : detection->inliers)
            if (detection->plane.SignedDistance(cloud.points[i]) > noise) above_noise.push_back(i);
          bottom = cloud.Select(above_noise);
        }
        cloud = cloud.Select(detection->kept);
      } else if (o.plane_mode == PlaneMode::kRequired) {
        return detection.status();
      } else {
        result.plane_note = detection.status().message();
      }
      report.time_ms = MsSince(t0);
      report.points_out = cloud.size();
    }
    result.steps.push_back(report);
    if (cloud.empty())
      return InvalidInput("plane step removed every point: nothing stands on the plane (band " +
                          Num(o.plane_distance_m) + " m)");
  }
  // 5. density
  SQ_RETURN_IF_ERROR(keep("density", o.density_min_neighbours > 0,
                          "fewer than " + std::to_string(o.density_min_neighbours) + " neighbours within " +
                              Num(o.density_radius_m) + " m",
                          [&] { return Kept(DensityFilterIndices(cloud, o.density_radius_m, o.density_min_neighbours)); }));
  // 6. outliers
  SQ_RETURN_IF_ERROR(keep("outliers", o.outlier_mean_k > 0,
                          "mean distance to " + std::to_string(o.outlier_mean_k) + " neighbours above mean + " +
                              Num(o.outlier_stddev_mul) + " sigma",
                          [&] { return Kept(StatisticalOutlierIndices(cloud, o.outlier_mean_k, o.outlier_stddev_mul)); }));
  // 7. cluster
  {
    FilterStepReport report{"cluster", o.cluster, cloud.size(), cloud.size(), 0.0};
    if (o.cluster) {
      const auto t0 = Clock::now();
      const auto clusters = EuclideanClusters(cloud, o.cluster_tolerance_m, o.cluster_min_points, o.cluster_max_points);
      std::size_t clustered = 0;
      for (const auto& c : clusters) {
        result.clusters.push_back(cloud.Select(c));
        clustered += c.size();
      }
      if (result.plane) {
        result.bottom_points =
            GiveBackBottom(bottom, *result.plane, std::max(o.voxel_size_m, 0.005), &result.clusters);
        std::stable_sort(result.clusters.begin(), result.clusters.end(),
                         [](const PointCloud& a, const PointCloud& b) { return a.size() > b.size(); });
        OrderStandingFirst(*result.plane, o.plane_distance_m, &result.clusters);
      }
      report.time_ms = MsSince(t0);
      report.points_out = clustered;
    }
    result.steps.push_back(report);
    if (o.cluster && result.clusters.empty())
      return Infeasible("cluster step found no cluster of at least " + std::to_string(o.cluster_min_points) +
                        (o.cluster_max_points == std::numeric_limits<std::size_t>::max()
                             ? std::string()
                             : " and at most " + std::to_string(o.cluster_max_points)) +
                        " points (tolerance " + Num(o.cluster_tolerance_m) + " m) among " +
                        std::to_string(cloud.size()) + " points" +
                        (result.plane ? " left after the plane step took " + std::to_string(result.plane_inliers) +
                                            " points for the table (an object-only cloud: --plane off)"
                                      : std::string()));
  }
  // 8. choose
  {
    FilterStepReport report{"choose", o.cluster, result.steps.back().points_out + result.bottom_points, cloud.size(), 0.0};
    if (o.cluster) {
      const auto t0 = Clock::now();
      auto chosen = ChooseCluster(result.clusters, o);
      if (!chosen.ok()) return chosen.status();
      result.chosen = *chosen;
      result.object = result.clusters[result.chosen];
      report.time_ms = MsSince(t0);
    } else {
      result.object = std::move(cloud);
    }
    report.points_out = result.object.size();
    result.steps.push_back(report);
  }
  result.object.frame = input.frame;
  for (auto& c : result.clusters) c.frame = input.frame;
  result.total_time_ms = MsSince(t_start);
  return result;
}

}  // namespace sq
