#pragma once
// Uniform cell grid for the kernel's box support (DESIGN.md §1): cells of side ≥ 2a,
// so every neighbor of a point lies in its own cell or the 3^d cells around it.
// Built by a counting sort over cell buckets in O(N). Cells are stored densely when the
// particles' bounding box is compact, and in a spatial hash of 2N buckets otherwise
// (a particle thrown far away must not allocate a huge grid); the hash case rejects
// particles of colliding cells by their stored cell coordinates.
#include <cstdint>
#include <vector>

#include "mlsrk/periodic_box.hpp"
#include "mlsrk/types.hpp"

namespace mlsrk {

template <int Dim>
class NeighborGrid {
 public:
  // Sorts the points into cells of side at least `cell_size`. Periodic axes of `box`
  // must be at least 3 cells long; points are wrapped into the box along them.
  void build(const Vec<Dim>* points, Index count, double cell_size, const PeriodicBox<Dim>& box);

  // Calls f(j, d) for every point j with |d_k| < radius on every axis, where
  // d = x_j − q (minimum image). Requires radius ≤ cell size.
  template <class F>
  void for_each_near(const Vec<Dim>& q, double radius, F&& f) const;

  // order()[k] is the index of the k-th point in cell order (for reordering storage).
  const std::vector<Index>& order() const { return sorted_; }
  Index bucket_count() const { return static_cast<Index>(bucket_start_.size()) - 1; }
  bool hashed() const { return hashed_; }
  double cell_size(int k) const { return cell_size_[k]; }

 private:
  IVec<Dim> cell_of(const Vec<Dim>& x) const;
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
  std::vector<IVec<Dim>> sorted_cell_;  // cell of sorted_[k] (hash case only)
};

// Neighbor lists in CSR form: row i lists every j with |x_j − x_i|_k < radius.
struct NeighborList {
  std::vector<Index> offsets;         // size rows + 1
  std::vector<std::int32_t> indices;  // size offsets.back()
  Index rows() const { return static_cast<Index>(offsets.size()) - 1; }
  Index nnz() const { return offsets.empty() ? 0 : offsets.back(); }
};

// Rows for `queries` against the points the grid was built on. Two passes (count, fill)
// over the rows in parallel; every row is in the grid's fixed visiting order, so the
// result does not depend on the thread count.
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
template <class F>
inline void NeighborGrid<Dim>::for_each_near(const Vec<Dim>& q, double radius, F&& f) const {
  const IVec<Dim> center = cell_of(box_.wrap(q));
  constexpr int kCells = Dim == 2 ? 9 : 27;
  for (int n = 0; n < kCells; ++n) {
    IVec<Dim> c = center;
    int rest = n;
    for (int k = 0; k < Dim; ++k) {
      c[k] += rest % 3 - 1;
      rest /= 3;
    }
    const Index bucket = bucket_of(c);
    if (bucket < 0) continue;
    IVec<Dim> wrapped = c;
    if (hashed_)
      for (int k = 0; k < Dim; ++k)
        if (box_.periodic[k]) wrapped[k] = ((c[k] % extent_[k]) + extent_[k]) % extent_[k];
    for (Index s = bucket_start_[bucket]; s < bucket_start_[bucket + 1]; ++s) {
      if (hashed_ && sorted_cell_[s] != wrapped) continue;  // another cell in this bucket
      const Index j = sorted_[s];
      const Vec<Dim> d = box_.displacement(q, points_[j]);
      bool inside = true;
      for (int k = 0; k < Dim; ++k) inside = inside && std::abs(d[k]) < radius;
      if (inside) f(j, d);
    }
  }
}

}  // namespace mlsrk
