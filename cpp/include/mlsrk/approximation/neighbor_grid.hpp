#pragma once
// Uniform cell grid for the kernel's box support (docs/design.md §1): cells of side ≥ 2a,
// so every neighbor of a point lies in its own cell or the 3^d cells around it.
// Built by a counting sort over cell buckets in O(N). Cells are stored densely when the
// particles' bounding box is compact, and in a spatial hash of 2N buckets otherwise
// (a particle thrown far away must not allocate a huge grid); the hash case rejects
// particles of colliding cells by their stored cell coordinates.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "mlsrk/approximation/neighbor_list.hpp"
#include "mlsrk/core/periodic_box.hpp"
#include "mlsrk/core/types.hpp"

namespace mlsrk {

template <int Dim>
class NeighborGrid {
 public:
  // Sorts the points into cells of side at least `cell_size`. Periodic axes of `box`
  // must be at least 3 cells long; points are wrapped into the box along them.
  void build(const Vec<Dim>* points, Index count, double cell_size, const PeriodicBox<Dim>& box);

  // Calls f(j, d) for every point j with |d_k| < radius on every axis, where
  // d = x_j − q (minimum image). Any radius works; cells of about half the radius
  // (5^d cells scanned) test fewer candidates than cells of the radius (3^d cells).
  // Along a periodic axis the radius must not exceed half the period.
  template <class F>
  void for_each_near(const Vec<Dim>& q, double radius, F&& f) const;

  // Writes to out[used, ...), in the order for_each_near visits them, the points j with
  // |d_k| < radius, and advances `used` (the neighbor-list build); `out` grows as needed,
  // its entries from `used` on are scratch.
  void append_near(const Vec<Dim>& q, double radius, std::vector<std::int32_t>& out, size_t& used) const;

  // order()[k] is the index of the k-th point in cell order (for reordering storage).
  const std::vector<Index>& order() const { return sorted_; }
  Index bucket_count() const { return static_cast<Index>(bucket_start_.size()) - 1; }
  bool hashed() const { return hashed_; }
  double cell_size(int k) const { return cell_size_[k]; }

 private:
  IVec<Dim> cell_of(const Vec<Dim>& x) const;
  // Calls visit_run(begin, end, cell) for the ranges [begin, end) of sorted points in the cells
  // around q, in a fixed order; cell is null, or (hash case) the cell a point must have.
  template <class Run>
  void scan_runs(const Vec<Dim>& q, double radius, Run&& run) const;
  // Whether sorted point s is a neighbor of q (d = its minimum-image offset).
  bool candidate(Index s, const Vec<Dim>& q, double radius, const IVec<Dim>* cell, Vec<Dim>& d) const;
  // Bucket index of a cell, or −1 for a cell outside a dense grid.
  Index bucket_of(IVec<Dim> c) const;

  const Vec<Dim>* points_ = nullptr;
  PeriodicBox<Dim> box_;
  Vec<Dim> origin_;
  Vec<Dim> cell_size_;
  IVec<Dim> extent_;  // cells per axis (dense grid and periodic axes)
  bool hashed_ = false;
  Index hash_mask_ = 0;
  std::vector<Index> bucket_start_;  // CSR over buckets into sorted_
  std::vector<Index> sorted_;        // point indices grouped by bucket
  std::vector<Vec<Dim>> sorted_x_;   // points_[sorted_[k]]: the scan reads positions in order
  std::vector<IVec<Dim>> sorted_cell_;  // cell of sorted_[k] (hash case only)
  std::vector<std::int32_t> thread_counts_;  // the parallel counting sort's per-thread counts
};

// Rows for `queries` against the points the grid was built on, filled in parallel
// (fill_neighbor_rows); every row is in the grid's fixed visiting order, so the result
// does not depend on the thread count.
template <int Dim>
void build_neighbor_list(const NeighborGrid<Dim>& grid, const Vec<Dim>* queries, Index query_count,
                         double radius, NeighborList& out);

// ---------------------------------------------------------------------------------------

namespace detail {
inline std::uint64_t mix_hash(std::uint64_t h) {
  // splitmix64 finalizer: spreads neighboring cell keys over the table.
  h ^= h >> 30;
  h *= 0xbf58476d1ce4e5b9ULL;
  h ^= h >> 27;
  h *= 0x94d049bb133111ebULL;
  h ^= h >> 31;
  return h;
}
}  // namespace detail

template <int Dim>
inline IVec<Dim> NeighborGrid<Dim>::cell_of(const Vec<Dim>& x) const {
  IVec<Dim> c;
  for (int k = 0; k < Dim; ++k) {
    c[k] = static_cast<std::int64_t>(std::floor((x[k] - origin_[k]) / cell_size_[k]));
    if (box_.periodic[k]) {
      c[k] %= extent_[k];
      if (c[k] < 0) c[k] += extent_[k];
    }
  }
  return c;
}

template <int Dim>
inline Index NeighborGrid<Dim>::bucket_of(IVec<Dim> c) const {
  for (int k = 0; k < Dim; ++k)
    if (box_.periodic[k]) {
      c[k] %= extent_[k];
      if (c[k] < 0) c[k] += extent_[k];
    }
  if (!hashed_) {
    Index lin = 0;
    for (int k = Dim - 1; k >= 0; --k) {
      if (c[k] < 0 || c[k] >= extent_[k]) return -1;
      lin = lin * extent_[k] + c[k];
    }
    return lin;
  }
  std::uint64_t h = 0;
  for (int k = 0; k < Dim; ++k) h = detail::mix_hash(h ^ static_cast<std::uint64_t>(c[k]));
  return static_cast<Index>(h & static_cast<std::uint64_t>(hash_mask_));
}

template <int Dim>
template <class Run>
inline void NeighborGrid<Dim>::scan_runs(const Vec<Dim>& q, double radius, Run&& visit_run) const {
  const IVec<Dim> center = cell_of(box_.wrap(q));
  // Cells within `radius` on each axis: reach R_k = ⌈radius / cell_k⌉, (2R+1)^d cells.
  int reach[Dim], width[Dim];
  for (int k = 0; k < Dim; ++k) {
    reach[k] = static_cast<int>(std::ceil(radius / cell_size_[k] - 1e-12));
    if (box_.periodic[k] && 2 * reach[k] + 1 > extent_[k]) reach[k] = static_cast<int>((extent_[k] - 1) / 2);
    width[k] = 2 * reach[k] + 1;
  }
  if (!hashed_) {
    // Dense grid: along axis 0 the cells of one row are consecutive buckets, so each
    // row of the window is one contiguous run of sorted points.
    int rows = 1;
    for (int k = 1; k < Dim; ++k) rows *= width[k];
    for (int n = 0; n < rows; ++n) {
      IVec<Dim> c = center;
      int rest = n;
      bool outside = false;
      for (int k = 1; k < Dim; ++k) {
        c[k] += rest % width[k] - reach[k];
        rest /= width[k];
        if (box_.periodic[k]) c[k] = ((c[k] % extent_[k]) + extent_[k]) % extent_[k];
        else if (c[k] < 0 || c[k] >= extent_[k]) outside = true;
      }
      if (outside) continue;
      std::int64_t lo = center[0] - reach[0], hi = center[0] + reach[0];
      // Up to two runs when the window wraps around a periodic axis 0.
      std::int64_t runs[2][2] = {{lo, hi}, {1, 0}};
      if (box_.periodic[0]) {
        if (lo < 0) { runs[0][0] = 0; runs[1][0] = lo + extent_[0]; runs[1][1] = extent_[0] - 1; }
        if (hi >= extent_[0]) { runs[0][1] = extent_[0] - 1; runs[1][0] = 0; runs[1][1] = hi - extent_[0]; }
      } else {
        runs[0][0] = std::max<std::int64_t>(lo, 0);
        runs[0][1] = std::min<std::int64_t>(hi, extent_[0] - 1);
      }
      // c is inside the dense grid here: its row's buckets are consecutive from lin_row.
      Index lin_row = 0;
      for (int k = Dim - 1; k >= 1; --k) lin_row = lin_row * extent_[k] + c[k];
      lin_row *= extent_[0];
      for (auto& run : runs) {
        if (run[0] > run[1]) continue;
        visit_run(bucket_start_[lin_row + run[0]], bucket_start_[lin_row + run[1] + 1],
                  static_cast<const IVec<Dim>*>(nullptr));
      }
    }
    return;
  }
  int cells = 1;
  for (int k = 0; k < Dim; ++k) cells *= width[k];
  for (int n = 0; n < cells; ++n) {
    IVec<Dim> c = center;
    int rest = n;
    for (int k = 0; k < Dim; ++k) {
      c[k] += rest % width[k] - reach[k];
      rest /= width[k];
    }
    const Index bucket = bucket_of(c);
    IVec<Dim> wrapped = c;
    for (int k = 0; k < Dim; ++k)
      if (box_.periodic[k]) wrapped[k] = ((c[k] % extent_[k]) + extent_[k]) % extent_[k];
    visit_run(bucket_start_[bucket], bucket_start_[bucket + 1], &wrapped);  // other cells hashed here are skipped
  }
}

template <int Dim>
inline bool NeighborGrid<Dim>::candidate(Index s, const Vec<Dim>& q, double radius, const IVec<Dim>* cell,
                                         Vec<Dim>& d) const {
  d = box_.displacement(q, sorted_x_[s]);  // contiguous along a run of cells
  bool inside = cell == nullptr || sorted_cell_[s] == *cell;
  for (int k = 0; k < Dim; ++k) inside = inside & (std::abs(d[k]) < radius);
  return inside;
}

template <int Dim>
template <class F>
inline void NeighborGrid<Dim>::for_each_near(const Vec<Dim>& q, double radius, F&& f) const {
  scan_runs(q, radius, [&](Index begin, Index end, const IVec<Dim>* cell) {
    Vec<Dim> d;
    for (Index s = begin; s < end; ++s)
      if (candidate(s, q, radius, cell, d)) f(sorted_[s], d);
  });
}

template <int Dim>
inline void NeighborGrid<Dim>::append_near(const Vec<Dim>& q, double radius, std::vector<std::int32_t>& out,
                                           size_t& used) const {
  scan_runs(q, radius, [&](Index begin, Index end, const IVec<Dim>* cell) {
    // Every candidate is written, the count advances only for those inside: no branch on
    // the test, which is taken about half the time (a mispredicted branch per candidate
    // was most of the list build). `out` only grows (no per-row value-initialization).
    const size_t need = used + static_cast<size_t>(end - begin);
    if (need > out.size()) out.resize(std::max(need, 2 * out.size()));
    std::int32_t* o = out.data();
    size_t n = used;
    if (cell == nullptr && !box_.any_periodic()) {  // the common case, without the checks
      for (Index s = begin; s < end; ++s) {
        const Vec<Dim>& x = sorted_x_[s];
        bool inside = true;
        for (int k = 0; k < Dim; ++k) inside = inside & (std::abs(x[k] - q[k]) < radius);
        o[n] = static_cast<std::int32_t>(sorted_[s]);
        n += inside ? 1 : 0;
      }
    } else {
      Vec<Dim> d;
      for (Index s = begin; s < end; ++s) {
        o[n] = static_cast<std::int32_t>(sorted_[s]);
        n += candidate(s, q, radius, cell, d) ? 1 : 0;
      }
    }
    used = n;
  });
}

}  // namespace mlsrk
