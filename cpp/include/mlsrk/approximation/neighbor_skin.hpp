#pragma once
// Neighbor lists with a skin (Verlet 1967): the grid finds, once, the candidate pairs
// within R = s (1 + skin) of the kernel support s, and each step's lists are the
// candidates that lie within s, as long as no point has moved more than (R − s)/2 along
// any axis since that build (a pair's |d_k| then grew by less than R − s: no pair can
// have entered the support unseen). Filtering a short candidate row replaces the grid
// build, the scan of 5^d cells and the row sort.
//
// The points are the particles followed by their wall images, which are rebuilt (and
// renumbered) every step: an image is identified across steps by its source and its code
// (wall_ghosts.hpp), and the build's images are made with a margin of (R − s)/2, so that
// every image a particle can gain before the next rebuild is already among them. A step
// whose images are not all among the build's (a collider added, a near image without a
// row) rebuilds, like a move beyond the skin, a different particle count or a reorder.
//
// The lists equal a fresh build's (same pairs in the same order, rows sorted), so
// results are the same bits with and without a skin.
#include <vector>

#include "mlsrk/approximation/neighbor_grid.hpp"
#include "mlsrk/boundaries/collider.hpp"
#include "mlsrk/boundaries/wall_ghosts.hpp"

namespace mlsrk {

template <int Dim>
class SkinNeighbors {
 public:
  // Rows [0, rows) of `out` over the work points x (particles [0, n), n = xs.size(), then
  // the images `ghosts`): the pairs with |x_j − x_i|_k < support (open), rows sorted.
  // Reuses the candidates if it can, else rebuilds them; returns whether it rebuilt.
  bool update(const std::vector<Vec<Dim>>& xs, const std::vector<Collider<Dim>>& colliders,
              const DomainWalls<Dim>& walls, const PeriodicBox<Dim>& domain, double support, double skin,
              const WallGhosts<Dim>& ghosts, const std::vector<Vec<Dim>>& x, Index rows, NeighborList& out);
  // The next update rebuilds (storage reordered, particles or obstacles changed).
  void invalidate() { valid_ = false; }
  // Whether the candidates' radius suits the domain: every periodic axis at least 6 radii
  // long (the grid's scan window then never wraps onto itself).
  static bool usable(const PeriodicBox<Dim>& domain, double radius);
  const NeighborList& candidates() const { return candidates_; }

 private:
  // Maps this step's images to the build's; false if one is missing, lacks a row it
  // needs, or a point moved more than slack_ along an axis.
  bool match(const WallGhosts<Dim>& ghosts, const std::vector<Vec<Dim>>& x, const PeriodicBox<Dim>& domain);
  void rebuild(const std::vector<Vec<Dim>>& xs, const std::vector<Collider<Dim>>& colliders,
               const DomainWalls<Dim>& walls, const PeriodicBox<Dim>& domain);
  void filter(const std::vector<Vec<Dim>>& x, const PeriodicBox<Dim>& domain, Index rows, NeighborList& out) const;

  Index n_ = -1;                            // particles at the build
  double support_ = 0.0, radius_ = 0.0, slack_ = 0.0;
  bool valid_ = false;
  WallGhosts<Dim> images_;                  // the build's images (with the margin)
  std::vector<Vec<Dim>> built_x_;           // the build's points: particles, then images_
  std::vector<Index> images_start_, images_list_;  // CSR: the build's images of each particle
  std::vector<Index> build_of_ghost_;       // this step's image k → the build's image
  std::vector<Index> ghost_of_build_;       // the build's image → this step's, −1 if none
  NeighborGrid<Dim> grid_;
  NeighborList candidates_;                 // rows within radius_, in the build's numbering
};

}  // namespace mlsrk
