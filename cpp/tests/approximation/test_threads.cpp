// Thread-count independence (docs/design.md §1: all passes are gathers): neighbor lists, b, ∂b
// and the shape-function table are bit-identical for 1 and 2 OpenMP threads.
#include <cstring>
#include <random>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "check.hpp"
#include "lattice.hpp"
#include "mlsrk/approximation/correction.hpp"
#include "mlsrk/approximation/neighbor_grid.hpp"
#include "mlsrk/approximation/shape_functions.hpp"
#include "mlsrk/core/parallel.hpp"

using namespace mlsrk;
using mlsrk::test::ScopedContext;
using mlsrk::test::format;
using mlsrk::test::same_bits;

namespace {

template <int Dim>
struct Result {
  NeighborList list;
  CorrectionCache<Dim> cache;
  ShapeFunctionTable<Dim> table;
  std::vector<Index> order;
};

template <int Dim>
Result<Dim> run(int threads, const std::vector<Vec<Dim>>& x, const std::vector<double>& V,
                const std::vector<Vec<Dim>>& queries, const PeriodicBox<Dim>& box,
                const CorrectionParams& p) {
#ifdef _OPENMP
  omp_set_num_threads(threads);
#endif
  Result<Dim> r;
  NeighborGrid<Dim> grid;
  grid.build(x.data(), static_cast<Index>(x.size()), 2.0 * p.a, box);
  r.order = grid.order();
  build_neighbor_list(grid, x.data(), static_cast<Index>(x.size()), 2.0 * p.a, r.list);
  compute_correction<Dim>(p, box, x.data(), static_cast<Index>(x.size()), x.data(), V.data(),
                          r.list, r.cache);
  evaluate_shape_functions<Dim>(p, box, queries.data(), static_cast<Index>(queries.size()),
                                x.data(), V.data(), static_cast<Index>(x.size()), r.table);
  return r;
}

template <int Dim>
void test_case(bool periodic, double eps) {
  ScopedContext ctx(format("dim=%d periodic=%d eps=%g", Dim, periodic ? 1 : 0, eps));
  std::mt19937_64 rng(5 + Dim);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int m = Dim == 2 ? 120 : 24;
  std::vector<Vec<Dim>> x = mlsrk::test::jittered_lattice<Dim>(m, 1.0, 0.3, 5 + Dim).x;
  for (auto& p : x) p.array() += 0.5;  // cell centers of the box [0, m)^Dim
  // A collinear strand outside the block, so that the conditioning guard branch runs too.
  if (!periodic)
    for (int i = 0; i < 50; ++i) {
      Vec<Dim> p = Vec<Dim>::Constant(-10.0);
      p[0] = 0.8 * i;
      x.push_back(p);
    }
  std::vector<double> V(x.size());
  for (auto& v : V) v = 0.8 + 0.4 * u(rng);
  std::vector<Vec<Dim>> queries(5000);
  for (auto& q : queries)
    for (int k = 0; k < Dim; ++k) q[k] = (m + 4.0) * u(rng) - 2.0;
  PeriodicBox<Dim> box;
  if (periodic) {
    box.lo = Vec<Dim>::Zero();
    box.hi = Vec<Dim>::Constant(m);
    for (int k = 0; k < Dim; ++k) box.periodic[k] = true;
  }
  CorrectionParams p;
  p.a = 1.0;
  p.regularization = eps;

  const Result<Dim> r1 = run<Dim>(1, x, V, queries, box, p);
  const Result<Dim> r2 = run<Dim>(2, x, V, queries, box, p);
  CHECK(r1.list.nnz() > 0);
  CHECK(same_bits(r1.order, r2.order));
  CHECK(same_bits(r1.list.offsets, r2.list.offsets));
  CHECK(same_bits(r1.list.indices, r2.list.indices));
  CHECK(same_bits(r1.cache.b, r2.cache.b));
  CHECK(same_bits(r1.cache.db, r2.cache.db));
  CHECK(same_bits(r1.cache.guarded, r2.cache.guarded));
  CHECK(same_bits(r1.table.rows.offsets, r2.table.rows.offsets));
  CHECK(same_bits(r1.table.rows.indices, r2.table.rows.indices));
  CHECK(same_bits(r1.table.values, r2.table.values));
  CHECK(same_bits(r1.table.gradients, r2.table.gradients));
  CHECK(same_bits(r1.table.guarded, r2.table.guarded));
  long guarded = 0;
  for (auto g : r1.cache.guarded) guarded += g;
  if (!periodic && eps == 0.0) CHECK(guarded > 0);  // the strand exercised the guard
}

}  // namespace

int main() {
  // Every loop in parallel, also on these small sets (parallel.hpp).
  parallel_min_rows = 0;
  parallel_min_items = 0;
#ifndef _OPENMP
  std::printf("test_threads: built without OpenMP, skipped\n");
  return 77;
#else
  for (bool periodic : {false, true})
    for (double eps : {0.0, 1e-3}) {
      test_case<2>(periodic, eps);
      test_case<3>(periodic, eps);
    }
  omp_set_num_threads(2);
  int seen = 0;
#pragma omp parallel
  {
#pragma omp atomic
    ++seen;
  }
  CHECK_MSG(seen == 2, "2 threads requested, got " + std::to_string(seen));
  return mlsrk::test::report("test_threads");
#endif
}
