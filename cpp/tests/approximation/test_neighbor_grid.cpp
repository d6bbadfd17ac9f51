// Neighbor grid (docs/design.md §1): lists equal brute force on random sets in 2D and 3D, with
// and without periodic axes, in the dense and the hashed storage, for queries other than
// the particles, and with points exactly at cell faces and exactly at the search radius.
#include "mlsrk/approximation/neighbor_grid.hpp"

#include <algorithm>
#include <random>
#include <stdexcept>
#include <vector>

#include "check.hpp"
#include "lattice.hpp"

using namespace mlsrk;
using mlsrk::test::ScopedContext;
using mlsrk::test::format;

namespace {

template <int Dim>
std::vector<Vec<Dim>> random_points(std::mt19937_64& rng, Index n, const Vec<Dim>& lo,
                                    const Vec<Dim>& hi) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec<Dim>> x(static_cast<size_t>(n));
  for (auto& p : x)
    for (int k = 0; k < Dim; ++k) p[k] = lo[k] + (hi[k] - lo[k]) * u(rng);
  return x;
}

// Row of q by brute force: every j with |d_k| < radius, d the minimum-image offset.
template <int Dim>
std::vector<std::int32_t> brute_row(const PeriodicBox<Dim>& box, const std::vector<Vec<Dim>>& x,
                                    const Vec<Dim>& q, double radius) {
  std::vector<std::int32_t> row;
  for (size_t j = 0; j < x.size(); ++j) {
    const Vec<Dim> d = box.displacement(q, x[j]);
    bool inside = true;
    for (int k = 0; k < Dim; ++k) inside = inside && std::abs(d[k]) < radius;
    if (inside) row.push_back(static_cast<std::int32_t>(j));
  }
  return row;
}

// Builds grid and lists for `queries` against `x` and compares every row with brute force.
// Returns whether the grid used hashed storage.
template <int Dim>
bool compare_with_brute_force_cells(const PeriodicBox<Dim>& box, const std::vector<Vec<Dim>>& x,
                                    const std::vector<Vec<Dim>>& queries, double radius,
                                    double cell) {
  NeighborGrid<Dim> grid;
  grid.build(x.data(), static_cast<Index>(x.size()), cell, box);
  NeighborList list;
  build_neighbor_list(grid, queries.data(), static_cast<Index>(queries.size()), radius, list);
  CHECK(list.rows() == static_cast<Index>(queries.size()));
  long mismatched_rows = 0, total = 0;
  for (size_t q = 0; q < queries.size(); ++q) {
    std::vector<std::int32_t> row(list.indices.begin() + list.offsets[q],
                                  list.indices.begin() + list.offsets[q + 1]);
    std::sort(row.begin(), row.end());
    const auto ref = brute_row(box, x, queries[q], radius);
    total += static_cast<long>(ref.size());
    if (row != ref) {
      if (mismatched_rows < 3)
        CHECK_MSG(row == ref, format("row %zu: grid has %zu entries, brute force %zu", q,
                                     row.size(), ref.size()));
      ++mismatched_rows;
    }
    // The offset handed to the callback is the minimum-image displacement.
    grid.for_each_near(queries[q], radius, [&](Index j, const Vec<Dim>& d) {
      CHECK((d - box.displacement(queries[q], x[j])).cwiseAbs().maxCoeff() == 0.0);
    });
  }
  CHECK(mismatched_rows == 0);
  CHECK(total == list.nnz());
  CHECK(total > 0);
  // order() is a permutation of the points.
  std::vector<Index> order = grid.order();
  std::sort(order.begin(), order.end());
  bool permutation = order.size() == x.size();
  for (size_t i = 0; permutation && i < order.size(); ++i) permutation = order[i] == Index(i);
  CHECK(permutation);
  return grid.hashed();
}

// Both grid layouts: cells of the radius (3^d scanned) and of half the radius (5^d
// scanned, what the solver uses).
template <int Dim>
bool compare_with_brute_force(const PeriodicBox<Dim>& box, const std::vector<Vec<Dim>>& x,
                              const std::vector<Vec<Dim>>& queries, double radius) {
  const bool hashed = compare_with_brute_force_cells<Dim>(box, x, queries, radius, radius);
  bool periodic_ok = true;  // half cells need 5 cells along periodic axes
  for (int k = 0; k < Dim; ++k)
    if (box.periodic[k] && box.length(k) < 2.5 * radius) periodic_ok = false;
  if (periodic_ok) compare_with_brute_force_cells<Dim>(box, x, queries, radius, 0.5 * radius);
  return hashed;
}

// Symmetric support: j is in row i exactly when i is in row j (docs/design.md §1).
template <int Dim>
void check_symmetric(const PeriodicBox<Dim>& box, const std::vector<Vec<Dim>>& x, double radius) {
  NeighborGrid<Dim> grid;
  grid.build(x.data(), static_cast<Index>(x.size()), radius, box);
  NeighborList list;
  build_neighbor_list(grid, x.data(), static_cast<Index>(x.size()), radius, list);
  std::vector<std::vector<std::int32_t>> rows(x.size());
  for (size_t i = 0; i < x.size(); ++i) {
    rows[i].assign(list.indices.begin() + list.offsets[i], list.indices.begin() + list.offsets[i + 1]);
    std::sort(rows[i].begin(), rows[i].end());
  }
  long asymmetric = 0;
  for (size_t i = 0; i < x.size(); ++i)
    for (std::int32_t j : rows[i])
      if (!std::binary_search(rows[j].begin(), rows[j].end(), static_cast<std::int32_t>(i)))
        ++asymmetric;
  CHECK(asymmetric == 0);
}

template <int Dim>
void test_random(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const double radius = 1.0;  // 2a with a = 0.5
  const Vec<Dim> lo = Vec<Dim>::Constant(-3.0), hi = Vec<Dim>::Constant(7.0);
  const Index n = Dim == 2 ? 3000 : 6000;

  for (int mode = 0; mode < 3; ++mode) {  // 0: open, 1: all periodic, 2: axis 0 periodic
    ScopedContext ctx(format("dim=%d seed=%llu mode=%s", Dim, (unsigned long long)seed,
                             mode == 0 ? "open" : mode == 1 ? "all periodic" : "axis 0 periodic"));
    PeriodicBox<Dim> box;
    box.lo = lo;
    box.hi = hi;
    for (int k = 0; k < Dim; ++k) box.periodic[k] = mode == 1 || (mode == 2 && k == 0);
    // Along periodic axes the points also lie outside [lo, hi): the grid wraps them.
    Vec<Dim> plo = lo, phi = hi;
    for (int k = 0; k < Dim; ++k)
      if (box.periodic[k]) {
        plo[k] -= 4.0;
        phi[k] += 3.0;
      }
    const auto x = random_points<Dim>(rng, n, plo, phi);
    // Queries: the particles themselves, and points scattered beyond the bounding box.
    auto queries = random_points<Dim>(rng, 400, plo - Vec<Dim>::Constant(1.5),
                                      phi + Vec<Dim>::Constant(1.5));
    queries.insert(queries.end(), x.begin(), x.begin() + 400);
    const bool hashed_self = compare_with_brute_force<Dim>(box, x, x, radius);
    compare_with_brute_force<Dim>(box, x, queries, radius);
    CHECK(!hashed_self);  // a compact set stays dense
    check_symmetric<Dim>(box, x, radius);
  }
}

// One particle very far away: the dense grid would have ~1e7^(1..) cells, so the grid must
// switch to the spatial hash and still give exact lists.
template <int Dim>
void test_hashed() {
  std::mt19937_64 rng(99 + Dim);
  const double radius = 1.0;
  for (int mode = 0; mode < 2; ++mode) {  // 0: open, 1: last axis periodic
    ScopedContext ctx(format("hashed dim=%d mode=%s", Dim, mode ? "last axis periodic" : "open"));
    PeriodicBox<Dim> box;
    box.lo = Vec<Dim>::Zero();
    box.hi = Vec<Dim>::Constant(6.0);
    box.periodic[Dim - 1] = mode == 1;
    auto x = random_points<Dim>(rng, 1500, Vec<Dim>::Zero(), Vec<Dim>::Constant(6.0));
    Vec<Dim> far = Vec<Dim>::Constant(3.0);
    far[0] = 1.0e7;
    x.push_back(far);
    Vec<Dim> near_far = far;  // a companion inside the far particle's support
    near_far[0] += 0.5;
    x.push_back(near_far);
    auto queries = x;
    queries.push_back(far + Vec<Dim>::Constant(0.3));
    queries.push_back(Vec<Dim>::Constant(-0.5));
    NeighborGrid<Dim> grid;
    grid.build(x.data(), static_cast<Index>(x.size()), radius, box);
    CHECK(grid.hashed());
    CHECK(grid.bucket_count() <= 4 * static_cast<Index>(x.size()));
    CHECK(compare_with_brute_force<Dim>(box, x, queries, radius));
    check_symmetric<Dim>(box, x, radius);
  }
}

// Points on a lattice of spacing radius/2, aligned with the cell faces: pairs at exactly
// the radius must be excluded (open support), pairs on cell faces must be found.
template <int Dim>
void test_lattice_edges() {
  ScopedContext ctx(format("lattice edges dim=%d", Dim));
  const double radius = 1.0;
  const int m = Dim == 2 ? 16 : 8;
  const std::vector<Vec<Dim>> x = mlsrk::test::jittered_lattice<Dim>(m, 0.5, 0.0, 1).x;
  PeriodicBox<Dim> open;
  compare_with_brute_force<Dim>(open, x, x, radius);
  NeighborGrid<Dim> grid;
  grid.build(x.data(), static_cast<Index>(x.size()), radius, open);
  NeighborList list;
  build_neighbor_list(grid, x.data(), static_cast<Index>(x.size()), radius, list);
  // An interior point sees offsets {−0.5, 0, 0.5} per axis: 3^Dim neighbors.
  const Index interior = (Dim == 2) ? (m / 2) * m + m / 2 : ((m / 2) * m + m / 2) * m + m / 2;
  CHECK(list.offsets[interior + 1] - list.offsets[interior] == (Dim == 2 ? 9 : 27));

  PeriodicBox<Dim> periodic;
  periodic.lo = Vec<Dim>::Zero();
  periodic.hi = Vec<Dim>::Constant(0.5 * m);
  for (int k = 0; k < Dim; ++k) periodic.periodic[k] = true;
  compare_with_brute_force<Dim>(periodic, x, x, radius);
  NeighborGrid<Dim> pgrid;
  pgrid.build(x.data(), static_cast<Index>(x.size()), radius, periodic);
  NeighborList plist;
  build_neighbor_list(pgrid, x.data(), static_cast<Index>(x.size()), radius, plist);
  bool all_full = true;  // periodic lattice: every point is interior
  for (Index i = 0; i < plist.rows(); ++i)
    all_full = all_full && plist.offsets[i + 1] - plist.offsets[i] == (Dim == 2 ? 9 : 27);
  CHECK(all_full);
}

template <int Dim>
void test_bad_arguments() {
  ScopedContext ctx(format("bad arguments dim=%d", Dim));
  std::vector<Vec<Dim>> x(4, Vec<Dim>::Constant(0.5));
  PeriodicBox<Dim> box;
  box.hi = Vec<Dim>::Constant(2.5);  // 2.5 cells of side 1: too short to be periodic
  box.periodic[0] = true;
  NeighborGrid<Dim> grid;
  bool threw = false;
  try {
    grid.build(x.data(), 4, 1.0, box);
  } catch (const std::invalid_argument&) {
    threw = true;
  }
  CHECK(threw);
  threw = false;
  try {
    grid.build(x.data(), 4, 0.0, PeriodicBox<Dim>());
  } catch (const std::invalid_argument&) {
    threw = true;
  }
  CHECK(threw);
  // Empty set: every row is empty.
  grid.build(x.data(), 0, 1.0, PeriodicBox<Dim>());
  NeighborList list;
  build_neighbor_list(grid, x.data(), 4, 1.0, list);
  CHECK(list.rows() == 4 && list.nnz() == 0);
}

}  // namespace

int main() {
  for (std::uint64_t seed : {1u, 2u}) {
    test_random<2>(seed);
    test_random<3>(seed);
  }
  test_hashed<2>();
  test_hashed<3>();
  test_lattice_edges<2>();
  test_lattice_edges<3>();
  test_bad_arguments<2>();
  test_bad_arguments<3>();
  return mlsrk::test::report("test_neighbor_grid");
}
