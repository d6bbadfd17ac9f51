#pragma once
// Mirror ghosts at walls and colliders. The nodal-integrated weak form is traction-free
// wherever a neighborhood is one-sided, so a wall represented only by a velocity
// condition leaves a spurious boundary traction on the first particle rows (the second
// row of a resting column is pushed up at ~g·H/Δx). Each particle within 2·support of a
// wall therefore gets a mirror image behind it (position reflected across the tangent
// plane; velocity and stress reflected (R u, R σ Rᵀ) for slip/separate, the point image
// (−u, σ) for sticky, see stress() below) that
// takes part in every neighborhood: particles near walls see full neighborhoods and the
// wall pushes back with the fluid's own pressure. Corners of the domain box get the
// composite images. Images are rebuilt every step from the particles they mirror.
// Images that would fall outside their obstacle (thin or small obstacles) are dropped.
// Each image remembers its obstacle and normal, so that the push the obstacle gives the
// particles can be summed per contact patch (Coulomb friction, Solver::coulomb_friction).
// Each image has a code naming what it mirrors (image[]): with its source it identifies
// the image from one build to the next, which neighbor lists with a skin need
// (neighbor_skin.hpp).
#include <vector>
#include "mlsrk/core/parallel.hpp"
#include "mlsrk/core/prefix_sum.hpp"

#include "mlsrk/boundaries/collider.hpp"
#include "mlsrk/core/particles.hpp"

namespace mlsrk {

template <int Dim>
struct WallGhosts {
  std::vector<Index> source;        // mirrored particle
  std::vector<Vec<Dim>> x;          // ghost position
  std::vector<Mat<Dim>> reflection; // R (orthogonal, symmetric for one reflection)
  std::vector<Vec<Dim>> wall_velocity;
  std::vector<std::uint8_t> sticky;
  // The image's normal into the particles' side: a collider's at the source particle, or
  // for the walls ±1 along each axis whose face the image mirrors (two or three at the
  // box's edges and corners).
  std::vector<Vec<Dim>> normal;
  // What the image mirrors: for the domain's walls the mirrored axes (bit k) and their
  // side (bit Dim + k set for the upper face), for collider c the code kCollider + c.
  std::vector<std::int32_t> image;
  static constexpr std::int32_t kCollider = 64;
  // The obstacle image g mirrors: a collider's index, or −1 for the domain's walls.
  int obstacle(Index g) const { return image[g] >= kCollider ? image[g] - kCollider : -1; }
  // Ghosts [0, near) mirror particles within one support of the wall: only these can be
  // neighbors of real particles, so only these need a correction of their own.
  Index near = 0;

  Index size() const { return static_cast<Index>(source.size()); }

  Vec<Dim> velocity(Index k, const Vec<Dim>& u) const {
    const Vec<Dim> rel = u - wall_velocity[k];
    return wall_velocity[k] + (sticky[k] ? Vec<Dim>(-rel) : Vec<Dim>(reflection[k] * rel));
  }
  // The linear part of velocity(): the image's change for a change du of its source's.
  Vec<Dim> velocity_change(Index k, const Vec<Dim>& du) const {
    return sticky[k] ? Vec<Dim>(-du) : Vec<Dim>(reflection[k] * du);
  }
  Mat<Dim> stress(Index k, const Mat<Dim>& s) const {
    // A sticky image reverses the velocity (the image through a point of the wall, −I),
    // so its shear rate across the wall has the particle's sign, and so has its stress:
    // σ, not R σ Rᵀ, whose normal–tangential part has the opposite sign and cancels the
    // wall's shear traction (the mirrored shear of a slip wall). With R σ Rᵀ a sticky floor
    // held only the particles clamped by the contact constraint (within contact_distance,
    // e.g. an aligned bottom row at Δx/2): a 2D sand layer (φ = 30°, Δx = 0.01, 8 rows, on
    // a 20° slope) on a lattice rotated by 30° / 45° slid with μ = 0.84 / 0.34 tan φ
    // (0.96 aligned); with σ it slides with 0.975 / 0.98 tan φ (benchmarks/sand_repose.py
    // has the repose angles, which this moves by less than their run-to-run scatter).
    if (sticky[k]) return s;
    return reflection[k] * s * reflection[k].transpose();
  }

  void build(const std::vector<Vec<Dim>>& xs, const std::vector<Collider<Dim>>& colliders,
             const DomainWalls<Dim>& walls, const PeriodicBox<Dim>& domain, double support,
             double margin = 0.0);
};

template <int Dim>
void WallGhosts<Dim>::build(const std::vector<Vec<Dim>>& xs,
                            const std::vector<Collider<Dim>>& colliders,
                            const DomainWalls<Dim>& walls, const PeriodicBox<Dim>& domain,
                            double support, double margin) {
  // margin > 0 keeps, and counts as near, the images of particles up to `margin` farther
  // from the obstacle (the images a particle may gain while it moves by `margin`).
  const Index n = static_cast<Index>(xs.size());
  const double range = 2.0 * support + margin, near_range = support + margin;
  struct Image {
    Vec<Dim> x;
    Mat<Dim> R;
    Vec<Dim> v;
    bool sticky, near;
    Vec<Dim> n;
    std::int32_t code;
  };
  // Calls emit(image) for every image of particle i, in a fixed order.
  auto images_of = [&](Index i, auto&& emit) {
    const Vec<Dim> xi = xs[i];
    if (walls.enabled) {
      int axes[Dim], count = 0;
      double mirror[Dim];
      bool near_axis[Dim], upper[Dim];
      for (int k = 0; k < Dim; ++k) {
        if (walls.box.periodic[k]) continue;
        const double dlo = xi[k] - walls.box.lo[k], dhi = walls.box.hi[k] - xi[k];
        const double d = std::min(dlo, dhi);
        if (d >= range) continue;
        axes[count] = k;
        mirror[count] = dlo <= dhi ? 2.0 * walls.box.lo[k] - xi[k] : 2.0 * walls.box.hi[k] - xi[k];
        upper[count] = !(dlo <= dhi);
        near_axis[count] = d < near_range;
        ++count;
      }
      for (int subset = 1; subset < (1 << count); ++subset) {
        Image im{xi, Mat<Dim>::Identity(), Vec<Dim>::Zero(), walls.contact == Contact::Sticky, true,
                 Vec<Dim>::Zero(), 0};
        for (int s = 0; s < count; ++s)
          if (subset & (1 << s)) {
            im.x[axes[s]] = mirror[s];
            im.R(axes[s], axes[s]) = -1.0;
            im.near = im.near && near_axis[s];
            im.n[axes[s]] = upper[s] ? -1.0 : 1.0;  // into the box: the low face's points up
            im.code |= (1 << axes[s]) | (upper[s] ? 1 << (Dim + axes[s]) : 0);
          }
        emit(im);
      }
    }
    for (size_t ci = 0; ci < colliders.size(); ++ci) {
      const Collider<Dim>& c = colliders[ci];
      Vec<Dim> nrm;
      const double phi = c.distance(xi, nrm);
      if (phi >= range || phi < 0.0) continue;
      // Across a thin or small obstacle (a peg narrower than 2·range) the mirror point can
      // land beyond it, among the particles on the other side: keep only images that lie
      // inside the obstacle.
      Vec<Dim> n_ghost;
      const Vec<Dim> xg = xi - 2.0 * phi * nrm;
      if (!(c.distance(xg, n_ghost) < 0.0)) continue;
      Image im{domain.wrap(xg),
               Mat<Dim>(Mat<Dim>::Identity() - 2.0 * nrm * nrm.transpose()), c.velocity,
               c.contact == Contact::Sticky, phi < near_range, nrm,
               kCollider + static_cast<std::int32_t>(ci)};
      emit(im);
    }
  };

  // Count near and far images per particle, then fill: deterministic for any thread count.
  std::vector<Index> near_count(static_cast<size_t>(n) + 1, 0), far_count(static_cast<size_t>(n) + 1, 0);
#pragma omp parallel for schedule(static) if (parallel_items(n))
  for (Index i = 0; i < n; ++i) {
    Index a = 0, b = 0;
    images_of(i, [&](const Image& im) { (im.near ? a : b)++; });
    near_count[i + 1] = a;
    far_count[i + 1] = b;
  }
  inclusive_scan(near_count.data() + 1, n);
  inclusive_scan(far_count.data() + 1, n);
  near = near_count[n];
  const Index total = near + far_count[n];
  source.resize(static_cast<size_t>(total));
  x.resize(static_cast<size_t>(total));
  reflection.resize(static_cast<size_t>(total));
  wall_velocity.resize(static_cast<size_t>(total));
  sticky.resize(static_cast<size_t>(total));
  normal.resize(static_cast<size_t>(total));
  image.resize(static_cast<size_t>(total));
#pragma omp parallel for schedule(static) if (parallel_items(n))
  for (Index i = 0; i < n; ++i) {
    Index a = near_count[i], b = near + far_count[i];
    images_of(i, [&](const Image& im) {
      const Index k = im.near ? a++ : b++;
      source[k] = i;
      x[k] = im.x;
      reflection[k] = im.R;
      wall_velocity[k] = im.v;
      sticky[k] = im.sticky ? 1 : 0;
      normal[k] = im.n;
      image[k] = im.code;
    });
  }
}

}  // namespace mlsrk
