#include "mlsrk/approximation/neighbor_grid.hpp"
#include "mlsrk/core/parallel.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>


namespace mlsrk {

template <int Dim>
void NeighborGrid<Dim>::build(const Vec<Dim>* points, Index count, double cell_size,
                              const PeriodicBox<Dim>& box) {
  if (!(cell_size > 0.0)) throw std::invalid_argument("cell_size must be > 0");
  points_ = points;
  box_ = box;

  Vec<Dim> lo = Vec<Dim>::Constant(0.0), hi = Vec<Dim>::Constant(0.0);
  if (count > 0) {
    lo = hi = box.wrap(points[0]);
    for (Index i = 1; i < count; ++i) {
      const Vec<Dim> x = box.wrap(points[i]);
      lo = lo.cwiseMin(x);
      hi = hi.cwiseMax(x);
    }
  }
  double dense_cells = 1.0;
  for (int k = 0; k < Dim; ++k) {
    if (box.periodic[k]) {
      const double L = box.length(k);
      const std::int64_t n = static_cast<std::int64_t>(std::floor(L / cell_size));
      if (n < 3)
        throw std::invalid_argument("periodic axis " + std::to_string(k) + " of length " +
                                    std::to_string(L) + " is shorter than 3 cells of side " +
                                    std::to_string(cell_size) + " (need length >= 3 * 2a)");
      origin_[k] = box.lo[k];
      cell_size_[k] = L / static_cast<double>(n);
      extent_[k] = n;
    } else {
      origin_[k] = lo[k];
      cell_size_[k] = cell_size;
      extent_[k] = static_cast<std::int64_t>(std::floor((hi[k] - lo[k]) / cell_size)) + 1;
    }
    dense_cells *= static_cast<double>(extent_[k]);
  }

  // Dense storage while the grid is not much larger than the particle count.
  const double dense_limit = std::max(8.0 * static_cast<double>(count), 65536.0);
  hashed_ = dense_cells > dense_limit;
  Index buckets;
  if (hashed_) {
    Index t = 1;
    while (t < 2 * std::max<Index>(count, 1)) t <<= 1;
    hash_mask_ = t - 1;
    buckets = t;
  } else {
    buckets = static_cast<Index>(dense_cells);
  }

  // Counting sort of the points by bucket, stable (equal buckets keep index order), in
  // parallel: each thread counts the points of its static block per bucket, a bucket's
  // points are placed thread after thread, so the order is the serial one for any thread
  // count (issue 13).
  std::vector<Index> bucket_of_point(static_cast<size_t>(count));
  std::vector<IVec<Dim>> cell_of_point;
  if (hashed_) cell_of_point.resize(static_cast<size_t>(count));
  bucket_start_.assign(static_cast<size_t>(buckets) + 1, 0);
  sorted_.resize(static_cast<size_t>(count));
  if (hashed_) sorted_cell_.resize(static_cast<size_t>(count));
  else sorted_cell_.clear();
  std::vector<std::int32_t>& counts = thread_counts_;  // [thread][bucket], kept between builds
  std::vector<Index> block_offset;
#pragma omp parallel if (parallel_items(count))
  {
    const ThreadBlock me(count);
    const int threads = me.threads, t = me.thread;
#pragma omp single
    {
      counts.assign(static_cast<size_t>(threads) * static_cast<size_t>(buckets), 0);
      block_offset.assign(static_cast<size_t>(threads) + 1, 0);
    }
    const Index begin = me.begin, end = me.end;
    std::int32_t* mine = counts.data() + static_cast<size_t>(t) * static_cast<size_t>(buckets);
    for (Index i = begin; i < end; ++i) {
      const IVec<Dim> c = cell_of(box.wrap(points[i]));
      bucket_of_point[i] = bucket_of(c);
      if (hashed_) cell_of_point[i] = c;
      ++mine[bucket_of_point[i]];
    }
#pragma omp barrier
    // Per bucket of this thread's block: each thread's offset within it (the counts of the
    // threads before), then the bucket starts, a prefix sum over the blocks.
    const Index b_begin = buckets * t / threads, b_end = buckets * (t + 1) / threads;
    Index block_sum = 0;
    for (Index b = b_begin; b < b_end; ++b) {
      std::int32_t before = 0;
      for (int u = 0; u < threads; ++u) {
        std::int32_t& c = counts[static_cast<size_t>(u) * static_cast<size_t>(buckets) + b];
        const std::int32_t here = c;
        c = before;
        before += here;
      }
      bucket_start_[b + 1] = before;
      block_sum += before;
    }
    block_offset[t + 1] = block_sum;
#pragma omp barrier
#pragma omp single
    for (int u = 0; u < threads; ++u) block_offset[u + 1] += block_offset[u];
    Index run = block_offset[t];
    for (Index b = b_begin; b < b_end; ++b) {
      run += bucket_start_[b + 1];
      bucket_start_[b + 1] = run;
    }
#pragma omp barrier
    for (Index i = begin; i < end; ++i) {
      const Index b = bucket_of_point[i];
      const Index s = bucket_start_[b] + mine[b]++;
      sorted_[s] = i;
      if (hashed_) sorted_cell_[s] = cell_of_point[i];
    }
  }
  sorted_x_.resize(static_cast<size_t>(count));
#pragma omp parallel for schedule(static) if (parallel_items(count))
  for (Index s = 0; s < count; ++s) sorted_x_[s] = points[sorted_[s]];
}

template <int Dim>
void build_neighbor_list(const NeighborGrid<Dim>& grid, const Vec<Dim>* queries, Index query_count,
                         double radius, NeighborList& out) {
  // The support is open: pairs at exactly `radius` (a lattice's second ring when a = Δx)
  // have zero weight, and round-off must not let them in.
  radius *= 1.0 - 1e-9;
  fill_neighbor_rows(query_count, out, [&](Index i, std::vector<std::int32_t>& buf, size_t& used) {
    grid.append_near(queries[i], radius, buf, used);
  });
}

template class NeighborGrid<2>;
template class NeighborGrid<3>;
template void build_neighbor_list<2>(const NeighborGrid<2>&, const Vec<2>*, Index, double, NeighborList&);
template void build_neighbor_list<3>(const NeighborGrid<3>&, const Vec<3>*, Index, double, NeighborList&);

}  // namespace mlsrk
