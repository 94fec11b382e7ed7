// Step 3: downsampling with pcl::UniformSampling, which keeps, in every occupied cubic voxel, the
// measured point nearest to the voxel centre. Unlike pcl::VoxelGrid (voxel centroids) it invents no
// point, so colour and extra fields stay exact and no point appears between an object and the
// background across a depth edge.
#include <cmath>
#include <limits>

#include <pcl/filters/uniform_sampling.h>

#include "filter_pcl.h"
#include "sq/filter/filter.h"

namespace sq {

namespace {

// pcl::UniformSampling on the points `subset` of `cloud`; appends the kept indices. The subset is
// copied into a cloud of its own because UniformSampling sizes its grid by the whole input cloud,
// not by the indices it is given.
void SampleSubset(const PointCloud& cloud, const std::vector<std::size_t>& subset, double voxel_size_m,
                  std::vector<std::size_t>* keep) {
  auto xyz = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  xyz->resize(subset.size());
  for (std::size_t k = 0; k < subset.size(); ++k) {
    const auto& p = cloud.points[subset[k]];
    (*xyz)[k] = pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  }
  pcl::UniformSampling<pcl::PointXYZ> sampling(/*extract_removed_indices=*/true);
  sampling.setInputCloud(xyz);
  sampling.setRadiusSearch(voxel_size_m);  // UniformSampling's name for the voxel side
  pcl::PointCloud<pcl::PointXYZ> sampled;
  sampling.filter(sampled);
  std::vector<char> removed(subset.size(), 0);
  for (auto k : *sampling.getRemovedIndices()) removed[k] = 1;
  for (std::size_t k = 0; k < subset.size(); ++k)
    if (!removed[k]) keep->push_back(subset[k]);
}

}  // namespace

Expected<std::vector<std::size_t>> DownsampleIndices(const PointCloud& cloud, double voxel_size_m) {
  if (!(voxel_size_m > 0.0)) return InvalidArgument("voxel size must be > 0");
  const std::vector<std::size_t> finite = FiniteIndices(cloud);
  if (finite.empty()) return finite;
  // UniformSampling numbers the voxels of the bounding box with an int, which overflows (silently)
  // past 2^31 voxels: a floor seen to 10 m at 3 mm is 10^10 voxels. So the cloud is cut into slabs
  // along its longest axis, on voxel boundaries, each small enough for UniformSampling.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (std::size_t i : finite) {
    lo = lo.cwiseMin(cloud.points[i]);
    hi = hi.cwiseMax(cloud.points[i]);
  }
  Eigen::Vector3d cells;
  for (int a = 0; a < 3; ++a) cells[a] = std::floor(hi[a] / voxel_size_m) - std::floor(lo[a] / voxel_size_m) + 1.0;
  int axis = 0;
  cells.maxCoeff(&axis);
  const double layer_cells = cells.prod() / cells[axis];
  const double max_cells = 0.5 * static_cast<double>(std::numeric_limits<int>::max());
  if (layer_cells > max_cells)
    return InvalidInput("downsampling: a " + std::to_string(voxel_size_m) + " m grid over the cloud's extent (" +
                           std::to_string((hi - lo).maxCoeff()) + " m) has too many voxels; crop first or use a "
                           "larger voxel");
  const auto layers_per_slab = static_cast<long long>(std::max(1.0, std::floor(max_cells / layer_cells)));
  const auto slabs = static_cast<std::size_t>((static_cast<long long>(cells[axis]) + layers_per_slab - 1) / layers_per_slab);

  std::vector<std::vector<std::size_t>> members(slabs);
  const double first_layer = std::floor(lo[axis] / voxel_size_m);
  for (std::size_t i : finite) {
    const auto layer = static_cast<long long>(std::floor(cloud.points[i][axis] / voxel_size_m) - first_layer);
    members[std::min<std::size_t>(slabs - 1, static_cast<std::size_t>(layer / layers_per_slab))].push_back(i);
  }
  std::vector<std::size_t> keep;
  for (const auto& m : members)
    if (!m.empty()) SampleSubset(cloud, m, voxel_size_m, &keep);
  std::sort(keep.begin(), keep.end());
  return keep;
}

}  // namespace sq
