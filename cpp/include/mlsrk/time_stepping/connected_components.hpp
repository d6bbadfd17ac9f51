#pragma once
// Labels the connected components of the neighbor graph: two free particles are in one
// component when a chain of neighbor-list entries joins them. The momentum projections
// (momentum_projection.hpp) act per component, so that a particle flying alone far away
// neither feels nor moves a body it does not touch: the rigid motion removed from one
// body's blending increments is that body's own.
//
// Kinematic particles (prescribed motion) and wall ghosts join nothing and get label −1.
// Union–find with path halving, serial over the rows in storage order; labels are
// numbered by first appearance, so the result does not depend on the thread count.
#include <cstdint>
#include <vector>

#include "mlsrk/approximation/neighbor_grid.hpp"

namespace mlsrk {

// Fills label[i] for the first n rows and returns the number of components.
inline Index label_components(Index n, const std::vector<std::uint8_t>& kinematic,
                              const NeighborList& list, std::vector<Index>& label) {
  std::vector<Index> parent(static_cast<size_t>(n));
  for (Index i = 0; i < n; ++i) parent[i] = i;
  auto find = [&](Index i) {
    while (parent[i] != i) {
      parent[i] = parent[parent[i]];
      i = parent[i];
    }
    return i;
  };
  const Index rows = std::min<Index>(n, list.rows());
  for (Index i = 0; i < rows; ++i) {
    if (kinematic[i]) continue;
    for (Index s = list.offsets[i]; s < list.offsets[i + 1]; ++s) {
      const Index j = list.indices[s];
      if (j >= n || j == i || kinematic[j]) continue;
      const Index ri = find(i), rj = find(j);
      if (ri != rj) parent[std::max(ri, rj)] = std::min(ri, rj);
    }
  }
  label.assign(static_cast<size_t>(n), -1);
  Index count = 0;
  for (Index i = 0; i < n; ++i) {
    if (kinematic[i]) continue;
    const Index r = find(i);
    // roots are the smallest index of their component, so label[r] is set before any i > r
    label[i] = r == i ? count++ : label[r];
  }
  return count;
}

}  // namespace mlsrk
