// Neighbor lists with a skin (neighbor_skin.hpp): on particles that move a little every
// step near walls and a moving collider, in 2D and 3D, with and without a periodic axis,
// the filtered lists equal a fresh build's entry for entry at every step; the candidates
// are reused (fewer builds than steps); a move beyond half the skin rebuilds and one
// within it does not; with 1 and 2 threads the lists are the same.
#include "mlsrk/approximation/neighbor_skin.hpp"

#include <random>
#include <vector>

#include "mlsrk/approximation/pair_table.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

#include "check.hpp"

using namespace mlsrk;
using mlsrk::test::ScopedContext;
using mlsrk::test::format;

namespace {

template <int Dim>
struct Scene {
  PeriodicBox<Dim> domain;
  DomainWalls<Dim> walls;
  std::vector<Collider<Dim>> colliders;
  std::vector<Vec<Dim>> xs;
  double support = 0.08;
  WallGhosts<Dim> ghosts;
  std::vector<Vec<Dim>> wx;
  Index rows = 0;

  Scene(std::mt19937_64& rng, Index n, bool periodic) {
    domain.lo = Vec<Dim>::Zero();
    domain.hi = Vec<Dim>::Ones();
    domain.periodic[0] = periodic;
    walls.box = domain;
    Collider<Dim> ball;
    ball.shape = ColliderShape::Sphere;
    ball.center = Vec<Dim>::Constant(0.5);
    ball.radius = 0.15;
    ball.velocity = Vec<Dim>::UnitX();
    colliders.push_back(ball);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (Index i = 0; i < n; ++i) {
      Vec<Dim> x;
      for (int k = 0; k < Dim; ++k) x[k] = u(rng);
      xs.push_back(x);
    }
  }
  // This step's images and work points (Solver::neighbor_pass).
  void images() {
    const Index n = static_cast<Index>(xs.size());
    ghosts.build(xs, colliders, walls, domain, support);
    wx = xs;
    wx.insert(wx.end(), ghosts.x.begin(), ghosts.x.end());
    rows = n + ghosts.near;
  }
  void fresh(NeighborList& out) const {
    NeighborGrid<Dim> grid;
    grid.build(wx.data(), static_cast<Index>(wx.size()), 0.5 * support, domain);
    build_neighbor_list(grid, wx.data(), rows, support, out);
    sort_neighbor_rows(out);
  }
  void move(std::mt19937_64& rng, double step) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (auto& x : xs) {
      for (int k = 0; k < Dim; ++k) x[k] = std::clamp(x[k] + step * u(rng), 0.0, 1.0 - 1e-12);
      x = domain.wrap(x);
    }
    colliders[0].center[0] += 0.3 * step;  // the collider's images move too
  }
};

bool same_lists(const NeighborList& a, const NeighborList& b) {
  return a.offsets == b.offsets && a.indices == b.indices;
}

template <int Dim>
void moving_points_match_fresh_builds(bool periodic) {
  ScopedContext ctx(format("dim %d, periodic axis 0: %d", Dim, periodic ? 1 : 0));
  std::mt19937_64 rng(7 + Dim);
  Scene<Dim> scene(rng, Dim == 2 ? 1500 : 3000, periodic);
  const double skin = 0.25;
  SkinNeighbors<Dim> skin_lists;
  CHECK(SkinNeighbors<Dim>::usable(scene.domain, scene.support * (1 + skin)));
  const int steps = 40;
  int builds = 0, equal = 0;
  for (int s = 0; s < steps; ++s) {
    scene.images();
    NeighborList fresh, reused;
    scene.fresh(fresh);
    builds += skin_lists.update(scene.xs, scene.colliders, scene.walls, scene.domain, scene.support, skin,
                                scene.ghosts, scene.wx, scene.rows, reused) ? 1 : 0;
    equal += same_lists(fresh, reused) ? 1 : 0;
    // a step moves each coordinate by up to 1/8 of the half skin
    scene.move(rng, 0.125 * 0.5 * skin * scene.support);
  }
  std::printf("dim %d periodic %d: %d builds in %d steps\n", Dim, periodic ? 1 : 0, builds, steps);
  CHECK(equal == steps);
  CHECK(builds > 1);            // moves beyond the skin rebuilt
  CHECK(builds < steps / 2);    // and the candidates were reused in between
  CHECK(scene.ghosts.size() > 0);
}

template <int Dim>
void half_skin_rule() {
  ScopedContext ctx(format("dim %d, half-skin rule", Dim));
  std::mt19937_64 rng(11);
  Scene<Dim> scene(rng, 800, false);
  scene.colliders.clear();
  const double skin = 0.2, half = 0.5 * skin * scene.support;
  SkinNeighbors<Dim> skin_lists;
  NeighborList out, fresh;
  auto update = [&]() {
    scene.images();
    return skin_lists.update(scene.xs, scene.colliders, scene.walls, scene.domain, scene.support, skin,
                             scene.ghosts, scene.wx, scene.rows, out);
  };
  CHECK(update());                       // the first update builds
  CHECK(!update());                      // nothing moved: reused
  // One particle in the middle, away from the walls, moves by 0.9 of half the skin: reused;
  // then by 1.1 of it (from the build): rebuilt.
  Index mid = 0;
  for (Index i = 0; i < static_cast<Index>(scene.xs.size()); ++i)
    if ((scene.xs[i] - Vec<Dim>::Constant(0.5)).norm() < 0.2) mid = i;
  const Vec<Dim> start = scene.xs[mid];
  scene.xs[mid][0] = start[0] + 0.9 * half;
  CHECK(!update());
  scene.fresh(fresh);
  CHECK(same_lists(fresh, out));
  scene.xs[mid][0] = start[0] + 1.1 * half;
  CHECK(update());
  scene.fresh(fresh);
  CHECK(same_lists(fresh, out));
  // After invalidate() it rebuilds even when nothing moved.
  skin_lists.invalidate();
  CHECK(update());
}

template <int Dim>
void threads_give_the_same_lists() {
#ifdef _OPENMP
  ScopedContext ctx(format("dim %d, 1 vs 2 threads", Dim));
  const Index saved_rows = parallel_min_rows.load();
  parallel_min_rows = 0;
  NeighborList lists[2];
  for (int t = 0; t < 2; ++t) {
    omp_set_num_threads(t + 1);
    std::mt19937_64 rng(3);
    Scene<Dim> scene(rng, 2000, false);
    SkinNeighbors<Dim> skin_lists;
    for (int s = 0; s < 6; ++s) {
      scene.images();
      skin_lists.update(scene.xs, scene.colliders, scene.walls, scene.domain, scene.support, 0.2, scene.ghosts,
                        scene.wx, scene.rows, lists[t]);
      scene.move(rng, 0.004);
    }
  }
  parallel_min_rows = saved_rows;
  CHECK(same_lists(lists[0], lists[1]));
#endif
}

}  // namespace

int main() {
  moving_points_match_fresh_builds<2>(false);
  moving_points_match_fresh_builds<2>(true);
  moving_points_match_fresh_builds<3>(false);
  moving_points_match_fresh_builds<3>(true);
  half_skin_rule<2>();
  half_skin_rule<3>();
  threads_give_the_same_lists<2>();
  threads_give_the_same_lists<3>();
  return mlsrk::test::report("test_neighbor_skin");
}
