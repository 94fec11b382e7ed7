// Private to the fit module: exact nearest-neighbour queries on a uniform grid of cubic cells,
// for the coverage term's samples (fit_coverage.cpp).
//
// Written here rather than taken from PCL's kd-tree (pcl::KdTreeFLANN): FLANN spent about 4 us
// per single-point query (its OpenMP region and allocations, perf), which made the coverage term
// twice as expensive as the 1,000-point data term beside it; the grid answers the same exact
// queries in a fraction of that (tested against brute force in tests/fit_coverage_test.cpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "sq/core/geometry.h"

namespace sq::internal {

// Exact nearest-neighbour search on a uniform grid of cubic cells: rings of cells (Chebyshev
// distance r from the query's cell) are scanned outwards until the best distance found is at most
// the least distance of any point in a cell further out, (r + the query's distance to the nearest
// face of its own cell) h.
struct PointGrid {
  Vector3d origin;
  double cell = 1.0;
  Eigen::Vector3i dims;
  std::vector<int> start;   // per cell: first index into `order`, cells in x-fastest order; size + 1
  std::vector<int> order;   // point indices grouped by cell
  // The points in `order`'s order: a cell's points are scanned contiguously rather than through
  // the indices (the queries were a quarter of a fit's time, most of it in those loads, perf).
  std::vector<Vector3d> sorted;
  const std::vector<Vector3d>* points = nullptr;

  void Build(const std::vector<Vector3d>& p) {
    points = &p;
    if (p.empty()) {
      dims = Eigen::Vector3i::Ones();
      start.assign(2, 0);
      return;
    }
    Vector3d lo = p.front(), hi = p.front();
    for (const Vector3d& q : p) {
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
    // About 2 points per occupied cell for a surface sample: h^2 = 2 A / N with A ~ the box's
    // largest face.
    const Vector3d extent = (hi - lo).cwiseMax(1e-9);
    const double face = std::max({extent.x() * extent.y(), extent.y() * extent.z(), extent.x() * extent.z()});
    cell = std::max(std::sqrt(2.0 * face / static_cast<double>(p.size())), 1e-9);
    // At most about 2 cells per point (memory), at most 256 per axis.
    const double max_cells = std::max(64.0, 2.0 * static_cast<double>(p.size()));
    for (;;) {
      for (int k = 0; k < 3; ++k) dims[k] = std::clamp(static_cast<int>(extent[k] / cell) + 1, 1, 256);
      if (static_cast<double>(dims.x()) * dims.y() * dims.z() <= max_cells) break;
      cell *= 1.25;
    }
    origin = lo;
    const std::size_t cells = static_cast<std::size_t>(dims.x()) * dims.y() * dims.z();
    std::vector<int> cell_of(p.size());
    start.assign(cells + 1, 0);
    for (std::size_t i = 0; i < p.size(); ++i) {
      cell_of[i] = Index(Clamp(CellOf(p[i])));
      ++start[static_cast<std::size_t>(cell_of[i]) + 1];
    }
    for (std::size_t c = 0; c < cells; ++c) start[c + 1] += start[c];
    order.resize(p.size());
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < p.size(); ++i) order[static_cast<std::size_t>(fill[cell_of[i]]++)] = static_cast<int>(i);
    sorted.resize(p.size());
    for (std::size_t m = 0; m < p.size(); ++m) sorted[m] = p[static_cast<std::size_t>(order[m])];
  }
  Eigen::Vector3i CellOf(const Vector3d& q) const {
    const Vector3d f = ((q - origin) / cell).array().floor();
    const Vector3d limited = f.cwiseMax(-1e6).cwiseMin(1e6);
    return limited.cast<int>();
  }
  Eigen::Vector3i Clamp(const Eigen::Vector3i& c) const {
    return c.cwiseMax(Eigen::Vector3i::Zero()).cwiseMin(dims - Eigen::Vector3i::Ones());
  }
  int Index(const Eigen::Vector3i& c) const { return (c.z() * dims.y() + c.y()) * dims.x() + c.x(); }

  // The nearest point to q other than index `skip` (-1: none skipped); -1 when there is none.
  int Nearest(const Vector3d& q, int skip) const {
    std::pair<double, int> best(0.0, -1);
    Search(q, 1, skip, &best);
    return best.second;
  }

  // The k nearest points to q other than `skip`, as (squared distance, index), nearest first;
  // ties in distance are ordered by index.
  void KNearest(const Vector3d& q, int count, int skip, std::vector<std::pair<double, int>>* out) const {
    out->resize(static_cast<std::size_t>(std::max(count, 0)));
    out->resize(static_cast<std::size_t>(Search(q, count, skip, out->data())));
  }

 private:
  // The k nearest into best[0, k), sorted by (squared distance, index); returns how many were
  // found. `best` is kept sorted by insertion: for the k <= 30 of the fit a shift of a few
  // entries costs less than a heap's sift (perf: the grid queries were a quarter of a noisy fit).
  int Search(const Vector3d& q, int count, int skip, std::pair<double, int>* best) const {
    if (order.empty() || count < 1) return 0;
    const Eigen::Vector3i c = CellOf(q);
    // The query's least distance to a face of its own cell, in cells: after ring r every point
    // not yet scanned lies outside the block of cells [c - r, c + r], at least (r + offset) h
    // away (0 when CellOf had to limit a far query, which only weakens the bound).
    const Eigen::Array3d f = ((q - origin) / cell).array() - c.cast<double>().array();
    const double offset = std::clamp(std::min(f.minCoeff(), (1.0 - f).minCoeff()), 0.0, 0.5);
    // Rings closer than the grid's box are empty.
    int r0 = 0;
    for (int a = 0; a < 3; ++a) r0 = std::max({r0, -c[a], c[a] - (dims[a] - 1)});
    const int r_max = r0 + dims.maxCoeff();
    int found = 0;
    // The k-th least squared distance so far (infinite until k are found).
    double worst = std::numeric_limits<double>::infinity();
    // The points of cells x0..x1 of row (y, z): contiguous in `sorted`, as cells are x-fastest
    // (one range per row rather than a call per cell, most of them empty: callgrind).
    auto visit_cells = [&](int x0, int x1, int y, int z) {
      const int row = (z * dims.y() + y) * dims.x();
      const int end = start[static_cast<std::size_t>(row + x1) + 1];
      for (int m = start[static_cast<std::size_t>(row + x0)]; m < end; ++m) {
        const double d2 = (sorted[static_cast<std::size_t>(m)] - q).squaredNorm();
        if (d2 > worst) continue;
        const int i = order[static_cast<std::size_t>(m)];
        if (i == skip) continue;
        const std::pair<double, int> candidate(d2, i);
        if (found == count && !(candidate < best[count - 1])) continue;
        int slot = found < count ? found++ : count - 1;
        for (; slot > 0 && candidate < best[slot - 1]; --slot) best[slot] = best[slot - 1];
        best[slot] = candidate;
        if (found == count) worst = best[count - 1].first;
      }
    };
    // Only the shell of ring r (cells at Chebyshev distance exactly r from c), clipped to the grid.
    for (int r = r0; r <= r_max; ++r) {
      const Eigen::Vector3i lo = Clamp(c - Eigen::Vector3i::Constant(r)), hi = Clamp(c + Eigen::Vector3i::Constant(r));
      for (int z = lo.z(); z <= hi.z(); ++z) {
        const bool z_face = std::abs(z - c.z()) == r;
        for (int y = lo.y(); y <= hi.y(); ++y) {
          if (z_face || std::abs(y - c.y()) == r) {
            visit_cells(lo.x(), hi.x(), y, z);
          } else {
            if (c.x() - r >= 0) visit_cells(c.x() - r, c.x() - r, y, z);
            if (r > 0 && c.x() + r <= dims.x() - 1) visit_cells(c.x() + r, c.x() + r, y, z);
          }
        }
      }
      const double reach = (r + offset) * cell;
      if (found == count && best[count - 1].first <= reach * reach) break;
    }
    return found;
  }
};

}  // namespace sq::internal
