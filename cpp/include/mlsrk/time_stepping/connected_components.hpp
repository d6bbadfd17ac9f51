#pragma once
// Labels the connected components of the neighbor graph: two free particles are in one
// component when a chain of neighbor-list entries joins them. The momentum projections
// (momentum_projection.hpp) act per component, so that a particle flying alone far away
// neither feels nor moves a body it does not touch: the rigid motion removed from one
// body's blending increments is that body's own.
//
// Kinematic particles (prescribed motion) and wall ghosts join nothing and get label −1.
// Union–find, each tree's root its smallest index (a union hangs the larger root under the
// smaller), with path halving. Given the pair table's mirror (pair_table.hpp), an edge
// (i, j) that row j holds too is taken once, from its smaller end. Parallel in
// static blocks of rows: a thread joins the edges inside its block (whose trees stay in
// the block: their roots are block members) and keeps the edges that leave it, which are
// joined afterwards in thread order. The components, hence the labels (numbered by their
// smallest index), do not depend on the thread count.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "mlsrk/approximation/neighbor_grid.hpp"
#include "mlsrk/core/parallel.hpp"

namespace mlsrk {

namespace detail {
inline Index find_root(std::vector<Index>& parent, Index i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}
inline void join(std::vector<Index>& parent, Index i, Index j) {
  const Index ri = find_root(parent, i), rj = find_root(parent, j);
  if (ri != rj) parent[std::max(ri, rj)] = std::min(ri, rj);
}
}  // namespace detail

// Fills label[i] for the first n rows and returns the number of components. mirror: the
// pair table's mirror of `list` (entry (j, i) of entry (i, j), −1 if none), or null.
inline Index label_components(Index n, const std::vector<std::uint8_t>& kinematic,
                              const NeighborList& list, std::vector<Index>& label,
                              const std::int64_t* mirror = nullptr) {
  std::vector<Index> parent(static_cast<size_t>(n));
  const Index rows = std::min<Index>(n, list.rows());
  std::vector<std::vector<std::pair<Index, Index>>> leaving;
#pragma omp parallel if (parallel_rows(rows))
  {
    const ThreadBlock block(rows);
#pragma omp single
    leaving.resize(static_cast<size_t>(block.threads));
    // (the single's barrier: every thread sees the resized list)
    std::vector<std::pair<Index, Index>>& out = leaving[static_cast<size_t>(block.thread)];
    for (Index i = block.begin; i < block.end; ++i) parent[i] = i;
    for (Index i = block.begin; i < block.end; ++i) {
      if (kinematic[i]) continue;
      for (Index s = list.offsets[i]; s < list.offsets[i + 1]; ++s) {
        const Index j = list.indices[s];
        if (j == i || j >= n || kinematic[j]) continue;
        if (j < i && mirror && mirror[s] >= 0) continue;  // taken from row j
        if (j >= block.begin && j < block.end) detail::join(parent, i, j);
        else out.emplace_back(i, j);
      }
    }
  }
  for (Index i = rows; i < n; ++i) parent[i] = i;
  for (const auto& out : leaving)
    for (const auto& [i, j] : out) detail::join(parent, i, j);
  label.assign(static_cast<size_t>(n), -1);
  Index count = 0;
  for (Index i = 0; i < n; ++i) {
    if (kinematic[i]) continue;
    const Index r = detail::find_root(parent, i);
    // roots are the smallest index of their component, so label[r] is set before any i > r
    label[i] = r == i ? count++ : label[r];
  }
  return count;
}

}  // namespace mlsrk
