#include "mlsrk/approximation/neighbor_skin.hpp"

#include <algorithm>
#include <stdexcept>

#include "mlsrk/approximation/pair_table.hpp"
#include "mlsrk/core/parallel.hpp"
#include "mlsrk/core/prefix_sum.hpp"

namespace mlsrk {

template <int Dim>
bool SkinNeighbors<Dim>::usable(const PeriodicBox<Dim>& domain, double radius) {
  for (int k = 0; k < Dim; ++k)
    if (domain.periodic[k] && domain.length(k) < 6.0 * radius) return false;
  return true;
}

template <int Dim>
bool SkinNeighbors<Dim>::update(const std::vector<Vec<Dim>>& xs, const std::vector<Collider<Dim>>& colliders,
                                const DomainWalls<Dim>& walls, const PeriodicBox<Dim>& domain, double support,
                                double skin, const WallGhosts<Dim>& ghosts, const std::vector<Vec<Dim>>& x,
                                Index rows, NeighborList& out) {
  const Index n = static_cast<Index>(xs.size());
  const double radius = support * (1.0 + skin);
  const bool same = valid_ && n == n_ && support == support_ && radius == radius_;
  bool rebuilt = false;
  if (!same || !match(ghosts, x, domain)) {
    n_ = n;
    support_ = support;
    radius_ = radius;
    // Half the skin, less a margin for the round-off of the displacements and for the
    // lists' open supports (both shrink the radius by 1e-9 relative).
    slack_ = 0.5 * (radius - support) - 1e-8 * radius;
    rebuild(xs, colliders, walls, domain);
    if (!match(ghosts, x, domain))  // the build's images include this step's by construction
      throw std::logic_error("SkinNeighbors: an image of this step is not among the build's");
    rebuilt = true;
  }
  filter(x, domain, rows, out);
  return rebuilt;
}

template <int Dim>
void SkinNeighbors<Dim>::rebuild(const std::vector<Vec<Dim>>& xs, const std::vector<Collider<Dim>>& colliders,
                                 const DomainWalls<Dim>& walls, const PeriodicBox<Dim>& domain) {
  const Index n = n_;
  // Images with a margin of slack_: a particle moving by up to slack_ comes at most that
  // much closer to a wall (colliders move too: their images are matched by position as
  // well, and a missing one rebuilds).
  images_.build(xs, colliders, walls, domain, support_, slack_);
  const Index total = n + images_.size();
  built_x_.resize(static_cast<size_t>(total));
#pragma omp parallel for schedule(static) if (parallel_items(total))
  for (Index k = 0; k < total; ++k) built_x_[k] = k < n ? xs[k] : images_.x[k - n];
  // Images per source particle (few: up to 2^d − 1 walls' and one per collider).
  images_start_.assign(static_cast<size_t>(n) + 1, 0);
  for (Index b = 0; b < images_.size(); ++b) ++images_start_[images_.source[b] + 1];
  inclusive_scan(images_start_.data() + 1, n);
  images_list_.resize(static_cast<size_t>(images_.size()));
  std::vector<Index> fill(images_start_.begin(), images_start_.end() - 1);
  for (Index b = 0; b < images_.size(); ++b) images_list_[fill[images_.source[b]]++] = b;
  // Cells of half the radius: 5^d cells scanned, as for the lists without a skin.
  grid_.build(built_x_.data(), total, 0.5 * radius_, domain);
  build_neighbor_list(grid_, built_x_.data(), n + images_.near, radius_, candidates_);
  // Rows sorted (the filter keeps their order). Not sort_neighbor_rows' insertion sort: the
  // storage is in the cell order of cells of side a, not of these cells of 1.2a (skin 0.2),
  // so the 125-entry rows of a 3D lattice come out far from sorted, where insertion sort is
  // quadratic. A row's entries are distinct: any sort gives the same row.
  const Index rows = candidates_.rows();
#pragma omp parallel for schedule(static) if (parallel_rows(rows))
  for (Index q = 0; q < rows; ++q)
    std::sort(candidates_.indices.begin() + candidates_.offsets[q], candidates_.indices.begin() + candidates_.offsets[q + 1]);
  valid_ = true;
}

template <int Dim>
bool SkinNeighbors<Dim>::match(const WallGhosts<Dim>& ghosts, const std::vector<Vec<Dim>>& x,
                               const PeriodicBox<Dim>& domain) {
  const Index n = n_, G = ghosts.size();
  build_of_ghost_.resize(static_cast<size_t>(G));
  ghost_of_build_.assign(static_cast<size_t>(images_.size()), -1);
  // Largest move along an axis since the build (minimum image: wrapping is no move).
  auto moved = [&](const Vec<Dim>& from, const Vec<Dim>& to) {
    return domain.displacement(from, to).cwiseAbs().maxCoeff();
  };
  double largest = 0.0;
  int missing = 0;
#pragma omp parallel for reduction(max : largest) reduction(+ : missing) schedule(static) if (parallel_items(G))
  for (Index k = 0; k < G; ++k) {
    Index found = -1;
    const Index src = ghosts.source[k];
    for (Index t = images_start_[src]; t < images_start_[src + 1]; ++t)
      if (images_.image[images_list_[t]] == ghosts.image[k]) found = images_list_[t];
    // A near image needs a row of its own among the build's.
    if (found < 0 || (k < ghosts.near && found >= images_.near)) {
      build_of_ghost_[k] = -1;
      ++missing;
      continue;
    }
    build_of_ghost_[k] = found;
    ghost_of_build_[found] = k;  // (source, code) is unique: no two k write one entry
    largest = std::max(largest, moved(built_x_[n + found], x[n + k]));
  }
  if (missing > 0) return false;
#pragma omp parallel for reduction(max : largest) schedule(static) if (parallel_items(n))
  for (Index i = 0; i < n; ++i) largest = std::max(largest, moved(built_x_[i], x[i]));
  return largest <= slack_;
}

template <int Dim>
void SkinNeighbors<Dim>::filter(const std::vector<Vec<Dim>>& x, const PeriodicBox<Dim>& domain, Index rows,
                                NeighborList& out) const {
  const Index n = n_;
  // The same test, on the same numbers, as NeighborGrid::append_near: the same pairs.
  const double radius = support_ * (1.0 - 1e-9);
  const bool periodic = domain.any_periodic();
  fill_neighbor_rows(rows, out, [&](Index i, std::vector<std::int32_t>& buf, size_t& used) {
    const Index row = i < n ? i : n + build_of_ghost_[i - n];
    const Index begin = candidates_.offsets[row], end = candidates_.offsets[row + 1];
    const size_t need = used + static_cast<size_t>(end - begin);
    if (need > buf.size()) buf.resize(std::max(need, 2 * buf.size()));
    std::int32_t* o = buf.data();
    const Vec<Dim> q = x[i];
    const size_t first = used;
    size_t m = used;
    for (Index s = begin; s < end; ++s) {
      const Index jb = candidates_.indices[s];
      const Index j = jb < n ? jb : (ghost_of_build_[jb - n] < 0 ? -1 : n + ghost_of_build_[jb - n]);
      if (j < 0) continue;  // an image of the build that this step does not have
      const Vec<Dim> d = periodic ? domain.displacement(q, x[j]) : Vec<Dim>(x[j] - q);
      bool inside = true;
      for (int k = 0; k < Dim; ++k) inside = inside & (std::abs(d[k]) < radius);
      o[m] = static_cast<std::int32_t>(j);
      m += inside ? 1 : 0;
    }
    // Particles keep their numbers; images may be numbered in another order than at the
    // build (near and far are separate blocks): insertion sort, linear on sorted rows.
    for (size_t a = first + 1; a < m; ++a) {
      const std::int32_t v = o[a];
      size_t b = a;
      for (; b > first && o[b - 1] > v; --b) o[b] = o[b - 1];
      o[b] = v;
    }
    used = m;
  });
}

template class SkinNeighbors<2>;
template class SkinNeighbors<3>;

}  // namespace mlsrk
