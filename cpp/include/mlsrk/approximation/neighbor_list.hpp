#pragma once
// Neighbor lists in CSR form, and the deterministic parallel fill every list builder uses.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "mlsrk/core/parallel.hpp"
#include "mlsrk/core/types.hpp"


namespace mlsrk {

// Row i lists its neighbors j (the grid's build: |x_j − x_i|_k < radius).
struct NeighborList {
  std::vector<Index> offsets;         // size rows + 1
  std::vector<std::int32_t> indices;  // size offsets.back()
  std::vector<std::vector<std::int32_t>> blocks;  // per-thread work space of the build, kept
  Index rows() const { return static_cast<Index>(offsets.size()) - 1; }
  Index nnz() const { return offsets.empty() ? 0 : offsets.back(); }
};

// Fills rows [0, rows) of `out` by append_row(i, buffer, used), which writes row i's
// entries to buffer[used, ...) (growing it as needed) and advances `used`. Each thread
// fills the rows of its static block into a buffer of its own, and the blocks are then
// concatenated in row order: the result is the same for any thread count.
template <class AppendRow>
void fill_neighbor_rows(Index rows, NeighborList& out, AppendRow&& append_row) {
  // Row length of the previous fill, to size the per-thread buffers once (the solver
  // refills every step with nearly the same counts).
  const double previous_row = out.rows() > 0 ? static_cast<double>(out.nnz()) / out.rows() : 0.0;
  out.offsets.assign(static_cast<size_t>(rows) + 1, 0);
  std::vector<std::vector<std::int32_t>>& blocks = out.blocks;  // kept: no page faults per fill
  std::vector<Index> block_begin, block_used;
#pragma omp parallel if (parallel_rows(rows))
  {
    const ThreadBlock me(rows);
    const int threads = me.threads, t = me.thread;
#pragma omp single
    {
      if (blocks.size() < static_cast<size_t>(threads)) blocks.resize(static_cast<size_t>(threads));
      block_begin.assign(static_cast<size_t>(threads) + 1, 0);
      block_used.assign(static_cast<size_t>(threads), 0);
    }
    const Index begin = me.begin, end = me.end;
    auto& local = blocks[t];
    const size_t expected = static_cast<size_t>(1.1 * previous_row * static_cast<double>(end - begin)) + 64;
    if (local.size() < expected) local.resize(expected);
    size_t used = 0;
    for (Index i = begin; i < end; ++i) {
      append_row(i, local, used);
      out.offsets[i + 1] = static_cast<Index>(used);
    }
    block_used[t] = static_cast<Index>(used);
#pragma omp barrier
#pragma omp single
    {
      for (int b = 0; b < threads; ++b) block_begin[b + 1] = block_begin[b] + block_used[b];
      out.indices.resize(static_cast<size_t>(block_begin[threads]));
    }
    for (Index i = begin; i < end; ++i) out.offsets[i + 1] += block_begin[t];
    std::copy(local.begin(), local.begin() + static_cast<std::ptrdiff_t>(used),
              out.indices.begin() + block_begin[t]);
  }
}

}  // namespace mlsrk
