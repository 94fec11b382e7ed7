// sq-filter: a raw single-view scene cloud in, the object's points (and the support plane) out.
// The chain and its order are documented in lib/filter/include/sq/filter/filter.h.
#include <cmath>
#include <string>
#include <vector>

#include "cli.h"
#include "sq/filter/filter.h"
#include "sq/io/file_io.h"
#include "sq/io/json_io.h"
#include "tool_io.h"

namespace {

using namespace sq;

std::string NumberedPath(const std::string& path, std::size_t k) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  const bool has_ext = dot != std::string::npos && (slash == std::string::npos || dot > slash + 1);
  return has_ext ? path.substr(0, dot) + "_" + std::to_string(k) + path.substr(dot) : path + "_" + std::to_string(k);
}

Eigen::Vector3d Vec(const std::vector<double>& v, std::size_t at = 0) { return {v[at], v[at + 1], v[at + 2]}; }

int Main(int argc, char** argv) {
  FilterOptions o;
  std::string output = "-", table, report, format = "auto", plane = PlaneModeName(o.plane_mode),
              side = TableSideName(o.table_side);
  std::vector<double> crop, up, viewpoint = {o.viewpoint.x(), o.viewpoint.y(), o.viewpoint.z()}, near, box;
  double up_max_angle_deg = o.up_max_angle_rad * 180.0 / M_PI;
  bool all = false, keep_below = false, no_cluster = false, cut_bottom = false;
  std::size_t cluster_max = 0;

  cli::OptionTable t({"sq-filter", "[options] [INPUT|-]",
                      "Cleans a single-view scene cloud and extracts one object, in this fixed order: drop non-finite "
                      "points, crop box, voxel downsampling (one measured point per voxel), support plane (the RANSAC plane "
                      "objects stand on, not a wall or an object's face; its inliers and the points below it removed, "
                      "normal towards the objects; none in an object-only cloud), density filter (keep a point "
                      "with at least N neighbours within R), statistical outlier removal, Euclidean clustering, choice "
                      "of the object cluster (largest, --near, --in-box). Colour and extra fields are kept.",
                      "  sq-filter scene.pcd --crop -1,-1,0,1,1,1.5 --table table.json | sq-fit -o mug.json\n"
                      "  sq-filter scene.pcd --all -o objects.pcd      # objects_0.pcd, objects_1.pcd, ...\n"
                      "  sq-filter cleanser.txt --plane off -o cleanser_clean.txt"});
  t.Output(&output, "output cloud, '-' for stdout; with --all the stem of the numbered files");
  cli::AddCloudFormatOption(&t, &format);
  t.String("table", 0, "FILE", "write the support plane {\"plane\": [a,b,c,d]} here (needs a plane)", &table);
  t.String("report", 0, "FILE", "write per-step counts and timings, the plane and the clusters as JSON", &report);
  t.Flag("all", 0, "write every cluster, largest first, to numbered files (needs -o FILE)", &all);
  t.Doubles("crop", 0, "X0,Y0,Z0,X1,Y1,Z1", "keep only points inside this box [m]", 6, &crop);
  t.Double("voxel", 0, "M", "downsampling voxel side [m], 0 = off", &o.voxel_size_m, 0.0, 1.0);
  t.Double("density-radius", 0, "M", "density filter radius [m]", &o.density_radius_m, 1e-6, 1.0);
  t.Int("density-min", 0, "N", "density filter: minimum neighbours within the radius, 0 = off",
        &o.density_min_neighbours, 0, 10000);
  t.Int("outlier-k", 0, "K", "statistical outlier removal: neighbours, 0 = off", &o.outlier_mean_k, 0, 1000);
  t.Double("outlier-stddev", 0, "S", "statistical outlier removal: threshold in standard deviations",
           &o.outlier_stddev_mul, 1e-6, 100.0);
  t.Choice("plane", 0, "support plane: off, optional (remove it if found, else keep every point) or required",
           {"off", "optional", "required"},
           &plane);
  t.Double("plane-distance", 0, "M", "plane inlier band [m]", &o.plane_distance_m, 1e-6, 1.0);
  t.Int("plane-iterations", 0, "N", "RANSAC iterations", &o.plane_max_iterations, 1, 1000000);
  t.Double("plane-min-fraction", 0, "F", "a candidate plane needs this share of the points", &o.plane_min_inlier_fraction,
           0.0, 1.0);
  t.Int("plane-candidates", 0, "N", "RANSAC planes judged for the support plane", &o.plane_candidates, 1, 20);
  t.Flag("cut-bottom", 0, "leave the objects' bottoms in the plane band (default: given back to the object)",
         &cut_bottom);
  t.Flag("keep-below", 0, "keep the points below the plane (default: removed with it)", &keep_below);
  t.Doubles("up", 0, "X,Y,Z", "expected plane normal (e.g. 0,0,1 in the iCub root frame); orients it", 3, &up);
  t.Double("up-max-angle-deg", 0, "DEG", "largest angle between the plane normal and --up", &up_max_angle_deg, 1e-4, 90.0);
  t.Choice("table-side", 0, "objects' side of the plane without --up: the viewpoint's or the clusters'",
           {"viewpoint", "clusters"}, &side);
  t.Doubles("viewpoint", 0, "X,Y,Z", "sensor position [m] (the origin for a cloud in the camera frame)", 3, &viewpoint);
  t.Double("cluster-tolerance", 0, "M", "Euclidean clustering distance [m]", &o.cluster_tolerance_m, 1e-6, 1.0);
  t.Size("cluster-min", 0, "N", "smallest cluster kept [points]", &o.cluster_min_points, 1);
  t.Size("cluster-max", 0, "N", "largest cluster kept [points], 0 = unbounded", &cluster_max);
  t.Flag("no-cluster", 0, "no clustering: the object is every point left", &no_cluster);
  t.Doubles("near", 0, "X,Y,Z", "choose the cluster whose centroid is nearest to this point", 3, &near);
  t.Doubles("in-box", 0, "X0,Y0,Z0,X1,Y1,Z1", "choose the cluster with the most points inside this box", 6, &box);
  auto parsed = t.Parse(argc, argv);
  if (parsed.exit_now) return parsed.exit_code;

  if (!crop.empty()) o.crop_min = Vec(crop), o.crop_max = Vec(crop, 3);
  o.plane_mode = plane == "off" ? PlaneMode::kOff : plane == "optional" ? PlaneMode::kOptional : PlaneMode::kRequired;
  o.plane_remove_below = !keep_below;
  o.plane_keep_bottom = !cut_bottom;
  if (!up.empty()) o.up = Vec(up);
  o.up_max_angle_rad = up_max_angle_deg * M_PI / 180.0;
  o.table_side = side == "clusters" ? TableSide::kClusters : TableSide::kViewpoint;
  o.viewpoint = Vec(viewpoint);
  o.cluster = !no_cluster;
  if (cluster_max > 0) o.cluster_max_points = cluster_max;
  if (!near.empty() && !box.empty()) return cli::Fail(InvalidArgument("--near and --in-box exclude each other"));
  if (!near.empty()) o.choice = ClusterChoice::kNearest, o.near_point = Vec(near);
  if (!box.empty()) o.choice = ClusterChoice::kInBox, o.choice_box_min = Vec(box), o.choice_box_max = Vec(box, 3);
  if (!table.empty() && o.plane_mode == PlaneMode::kOff) return cli::Fail(InvalidArgument("--table needs --plane on"));
  if (!table.empty()) o.plane_mode = PlaneMode::kRequired;
  if (all && (output == "-" || no_cluster)) return cli::Fail(InvalidArgument("--all needs -o FILE and clustering"));
  const CloudFormat out_format = cli::OutputCloudFormat(format, output);
  if (auto s = ValidateFilterOptions(o); !s.ok()) return cli::Fail(s);

  const std::string input = parsed.positional.empty() ? "-" : parsed.positional[0];
  auto cloud = cli::LoadCloud(input);
  if (!cloud.ok()) return cli::Fail(cloud.status());
  auto result = FilterScene(*cloud, o);
  if (!result.ok()) return cli::Fail(result.status().WithContext(DisplayName(input)));

  if (!result->plane_note.empty())
    cli::Warn(DisplayName(input) + ": no table found, so no plane removed (" + result->plane_note +
              "); an object-only cloud keeps all its points, --plane required refuses instead");
  for (std::size_t k = 0; k < result->plane_candidates.size(); ++k) {
    const auto& c = result->plane_candidates[k];
    cli::Detail("plane candidate " + std::to_string(k) + ": " + std::to_string(c.inliers) + " inliers, size " +
                std::to_string(c.size_m) + " m, " + std::to_string(c.below) + " behind, " +
                std::to_string(c.object_points) + " object points on it (largest " + std::to_string(c.largest_object_m) +
                " m): " + c.verdict + (c.chosen ? " (chosen)" : ""));
  }
  for (const auto& s : result->steps)
    if (s.enabled)
      cli::Detail(s.name + ": " + std::to_string(s.points_in) + " -> " + std::to_string(s.points_out) + " points (" +
                  std::to_string(s.removed()) + " removed) in " + std::to_string(s.time_ms) + " ms");
  if (result->plane) {
    const auto c = result->plane->Coefficients();
    cli::Detail("plane: [" + std::to_string(c[0]) + ", " + std::to_string(c[1]) + ", " + std::to_string(c[2]) + ", " +
                std::to_string(c[3]) + "], " + std::to_string(result->plane_inliers) + " inliers; " + std::to_string(result->bottom_points) +
                " band points given back to the clusters as their bottoms");
  }
  cli::Detail(std::to_string(result->clusters.size()) + " clusters; object: " + std::to_string(result->object.size()) +
              " points; total " + std::to_string(result->total_time_ms) + " ms");

  if (!table.empty())
    if (auto s = WriteJsonFile(PlaneToJson(*result->plane), table); !s.ok()) return cli::Fail(s);
  if (!report.empty())
    if (auto s = WriteJsonFile(result->ToJson(), report); !s.ok()) return cli::Fail(s);
  if (all) {
    for (std::size_t k = 0; k < result->clusters.size(); ++k) {
      const std::string path = NumberedPath(output, k);
      if (auto s = WriteCloud(result->clusters[k], path, out_format); !s.ok()) return cli::Fail(s);
      cli::Info(path + ": cluster " + std::to_string(k) + ", " + std::to_string(result->clusters[k].size()) + " points");
    }
    return cli::kExitOk;
  }
  if (auto s = WriteCloud(result->object, output, out_format); !s.ok()) return cli::Fail(s);
  return cli::kExitOk;
}

}  // namespace

int main(int argc, char** argv) { return sq::cli::RunTool("sq-filter", [&] { return Main(argc, argv); }); }
