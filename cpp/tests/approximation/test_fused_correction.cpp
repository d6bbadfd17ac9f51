// Fused correction + pair table (fused_correction.hpp) against the reference path
// (compute_correction with the pivoted LU, then build_pair_table): b, ∂b, N and ∇N agree
// to 1e-13 (relative to the row's largest value), guard flags and mirrors exactly, with and
// without the linear-gradient correction, ε = 0 and 1e-3, on jittered lattices in 2D and
// 3D with a collinear strand (the guard acts) and a lone point; and the fused pass is
// bit-identical for 1 and 2 threads.
#include "mlsrk/approximation/fused_correction.hpp"

#include <cstdio>
#include <cstring>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "check.hpp"
#include "mlsrk/core/parallel.hpp"
#include "lattice.hpp"

using namespace mlsrk;
using mlsrk::test::ScopedContext;
using mlsrk::test::format;
using mlsrk::test::same_bits;

namespace {

template <int Dim>
void check_fused(double eps, bool corrected, bool periodic) {
  ScopedContext ctx(format("dim %d, eps %g, corrected %d, periodic %d", Dim, eps, corrected ? 1 : 0,
                           periodic ? 1 : 0));
  const int m = Dim == 2 ? 16 : 7;
  const double dx = 0.1;
  auto set = mlsrk::test::jittered_lattice<Dim>(m, dx, 0.3, 11);
  PeriodicBox<Dim> box;
  if (periodic) {
    box.lo = Vec<Dim>::Constant(-0.5 * dx);
    box.hi = Vec<Dim>::Constant((m - 0.5) * dx);
    for (int k = 0; k < Dim; ++k) box.periodic[k] = true;
  } else {
    box.lo = Vec<Dim>::Constant(-10.0);
    box.hi = Vec<Dim>::Constant(10.0);
    for (int i = 0; i < 12; ++i) {  // collinear strand: the conditioning guard acts
      Vec<Dim> p = Vec<Dim>::Constant(-3.0);
      p[0] += 0.08 * i;
      set.x.push_back(p);
      set.V.push_back(std::pow(dx, Dim));
    }
    set.x.push_back(Vec<Dim>::Constant(5.0));  // a lone point: b = 0, ∂b = 0
    set.V.push_back(std::pow(dx, Dim));
  }
  const Index n = static_cast<Index>(set.x.size());
  CorrectionParams cp;
  cp.a = dx;
  cp.regularization = eps;
  const double support = kKernelSupport * cp.a;
  NeighborGrid<Dim> grid;
  grid.build(set.x.data(), n, 0.5 * support, box);
  NeighborList list;
  build_neighbor_list(grid, set.x.data(), n, support, list);
  sort_neighbor_rows(list);

  CorrectionCache<Dim> ref_cache, cache;
  PairTable<Dim> ref, table;
  compute_correction<Dim>(cp, box, set.x.data(), n, set.x.data(), set.V.data(), list, ref_cache);
  build_pair_table<Dim>(box, cp.a, set.x.data(), set.V.data(), n, list, ref_cache, corrected, ref);
  correct_and_tabulate<Dim>(cp, box, set.x.data(), set.V.data(), n, list, corrected, cache, table);

  double worst_b = 0.0, worst_N = 0.0, worst_G = 0.0;
  long guarded = 0;
  for (Index q = 0; q < n; ++q) {
    guarded += ref_cache.guarded[q];
    const double scale_b = std::max(ref_cache.b[q].cwiseAbs().maxCoeff(), 1e-300);
    const double scale_db = std::max(ref_cache.db[q].cwiseAbs().maxCoeff(), 1e-300);
    worst_b = std::max(worst_b, (cache.b[q] - ref_cache.b[q]).cwiseAbs().maxCoeff() / scale_b);
    worst_b = std::max(worst_b, (cache.db[q] - ref_cache.db[q]).cwiseAbs().maxCoeff() / scale_db);
    double scale_N = 1e-300, scale_G = 1e-300;
    for (Index s = list.offsets[q]; s < list.offsets[q + 1]; ++s) {
      scale_N = std::max(scale_N, std::abs(ref.N[s]));
      scale_G = std::max(scale_G, ref.G[s].cwiseAbs().maxCoeff());
    }
    for (Index s = list.offsets[q]; s < list.offsets[q + 1]; ++s) {
      worst_N = std::max(worst_N, std::abs(table.N[s] - ref.N[s]) / scale_N);
      worst_G = std::max(worst_G, (table.G[s] - ref.G[s]).cwiseAbs().maxCoeff() / scale_G);
    }
  }
  std::printf("%s: worst relative b/db %.2e, N %.2e, grad N %.2e, %ld guarded\n",
              mlsrk::test::context_string().c_str(), worst_b, worst_N, worst_G, guarded);
  CHECK(same_bits(cache.guarded, ref_cache.guarded));
  CHECK(same_bits(table.mirror, ref.mirror));
  CHECK_MSG(worst_b < 1e-13, format("b, db relative error %.3g", worst_b));
  CHECK_MSG(worst_N < 1e-13, format("N relative error %.3g", worst_N));
  CHECK_MSG(worst_G < 1e-13, format("grad N relative error %.3g", worst_G));
  if (!periodic && eps == 0.0) CHECK(guarded > 0);

#ifdef _OPENMP
  // Thread-count independence of the fused pass, bit for bit.
  CorrectionCache<Dim> c1, c2;
  PairTable<Dim> t1, t2;
  omp_set_num_threads(1);
  correct_and_tabulate<Dim>(cp, box, set.x.data(), set.V.data(), n, list, corrected, c1, t1);
  omp_set_num_threads(2);
  correct_and_tabulate<Dim>(cp, box, set.x.data(), set.V.data(), n, list, corrected, c2, t2);
  CHECK(same_bits(c1.b, c2.b));
  CHECK(same_bits(c1.db, c2.db));
  CHECK(same_bits(t1.N, t2.N));
  CHECK(same_bits(t1.G, t2.G));
  CHECK(same_bits(t1.mirror, t2.mirror));
  // A list that is not symmetric (every 7th entry of the even rows dropped): each mirror is
  // still the position of q in row j, or −1, for 1 to 3 threads (the blocked cursors).
  NeighborList one_sided;
  one_sided.offsets.push_back(0);
  for (Index q = 0; q < n; ++q) {
    for (Index s = list.offsets[q]; s < list.offsets[q + 1]; ++s)
      if (q % 2 || (s - list.offsets[q]) % 7 != 3) one_sided.indices.push_back(list.indices[s]);
    one_sided.offsets.push_back(static_cast<Index>(one_sided.indices.size()));
  }
  for (int threads = 1; threads <= 3; ++threads) {
    omp_set_num_threads(threads);
    CorrectionCache<Dim> c3;
    PairTable<Dim> t3;
    correct_and_tabulate<Dim>(cp, box, set.x.data(), set.V.data(), n, one_sided, corrected, c3, t3);
    long wrong = 0, missing = 0;
    for (Index q = 0; q < n; ++q)
      for (Index s = one_sided.offsets[q]; s < one_sided.offsets[q + 1]; ++s) {
        const std::int64_t expected = mirror_entry(one_sided, n, q, one_sided.indices[s]);
        wrong += t3.mirror[s] != expected;
        missing += expected < 0;
      }
    CHECK(wrong == 0);
    CHECK(missing > 0);
  }
  omp_set_num_threads(2);
#endif
}

}  // namespace

int main() {
  // Every loop in parallel, also on these small sets (parallel.hpp).
  parallel_min_rows = 0;
  parallel_min_items = 0;
  for (bool periodic : {false, true})
    for (bool corrected : {false, true})
      for (double eps : {0.0, 1e-3}) {
        check_fused<2>(eps, corrected, periodic);
        check_fused<3>(eps, corrected, periodic);
      }
  return mlsrk::test::report("test_fused_correction");
}
