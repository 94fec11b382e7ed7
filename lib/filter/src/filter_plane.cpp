// Step 6: the support plane by RANSAC (pcl::SACSegmentation, least-squares refit on the inliers),
// oriented so that h(p) = n . p + d > 0 on the side where objects stand (docs/design.md).
#include <cmath>
#include <string>

#include <pcl/ModelCoefficients.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/sac_segmentation.h>

#include "filter_pcl.h"
#include "sq/filter/filter.h"

namespace sq {
namespace {

// Orientation of the plane. A single view sees the table from above (nobody sees a table top from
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

}  // namespace

Expected<PlaneDetection> DetectSupportPlane(const PointCloud& cloud, const FilterOptions& o) {
  if (cloud.size() < 3) return Infeasible("plane: fewer than 3 points reach the plane step");
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setInputCloud(filter_internal::ToPclXyz(cloud));
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setDistanceThreshold(o.plane_distance_m);
  seg.setMaxIterations(o.plane_max_iterations);
  seg.setOptimizeCoefficients(true);
  if (o.up.squaredNorm() > 0.0) {
    const Eigen::Vector3d up = o.up.normalized();
    seg.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);  // normal within eps of the axis
    seg.setAxis(up.cast<float>());
    seg.setEpsAngle(o.up_max_angle_rad);
  } else {
    seg.setModelType(pcl::SACMODEL_PLANE);
  }
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coefficients;
  seg.segment(inliers, coefficients);

  const auto needed = static_cast<std::size_t>(std::ceil(o.plane_min_inlier_fraction * cloud.size()));
  if (coefficients.values.size() != 4 || inliers.indices.size() < std::max<std::size_t>(needed, 3))
    return Infeasible("plane: no plane holds " + std::to_string(needed) + " of the " + std::to_string(cloud.size()) +
                      " points within " + std::to_string(o.plane_distance_m) + " m (best: " +
                      std::to_string(inliers.indices.size()) + " points)" +
                      (o.up.squaredNorm() > 0.0 ? " with its normal near the given up direction" : ""));
  const auto& c = coefficients.values;
  auto plane = PlaneFromCoefficients(Eigen::Vector4d(c[0], c[1], c[2], c[3]));
  if (!plane.ok()) return Infeasible("plane: RANSAC returned a degenerate plane");

  PlaneDetection out;
  out.plane = Orient(*plane, cloud, o);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const double h = out.plane.SignedDistance(cloud.points[i]);
    if (std::abs(h) <= o.plane_distance_m) {
      out.inliers.push_back(i);
    } else if (h > 0.0 || !o.plane_remove_below) {
      out.kept.push_back(i);
    }
  }
  return out;
}

}  // namespace sq
