// Pair table (pair_table.hpp): sorted rows, mirrored entries that point back, and the
// identities the conservative scheme rests on, on jittered particle sets in 2D and 3D:
//   Σ_j G_qj = 0 (every row), and with the linear-gradient correction
//   Σ_j (x_j − x_q) ⊗ G_qj = I (every row with a healthy neighborhood), also for ε > 0,
// where the uncorrected gradients miss I by O(ε).
#include "mlsrk/approximation/pair_table.hpp"

#include <vector>

#include "check.hpp"
#include "lattice.hpp"

using namespace mlsrk;
using mlsrk::test::ScopedContext;

namespace {

template <int Dim>
void check_table(double regularization, bool corrected) {
  ScopedContext ctx("dim " + std::to_string(Dim) + ", eps " + std::to_string(regularization) +
                    (corrected ? ", corrected" : ", raw"));
  const int m = Dim == 2 ? 12 : 6;
  const double dx = 0.1;
  const auto set = mlsrk::test::jittered_lattice<Dim>(m, dx, 0.25, 7);
  const std::vector<Vec<Dim>>& x = set.x;
  const std::vector<double>& V = set.V;
  const Index n = static_cast<Index>(x.size());
  PeriodicBox<Dim> box;
  box.lo = Vec<Dim>::Constant(-10.0);
  box.hi = Vec<Dim>::Constant(10.0);
  CorrectionParams cp;
  cp.a = dx;
  cp.regularization = regularization;
  const double support = kKernelSupport * cp.a;
  NeighborGrid<Dim> grid;
  grid.build(x.data(), n, 0.5 * support, box);
  NeighborList list;
  build_neighbor_list(grid, x.data(), n, support, list);
  sort_neighbor_rows(list);
  CorrectionCache<Dim> cache;
  compute_correction<Dim>(cp, box, x.data(), n, x.data(), V.data(), list, cache);
  PairTable<Dim> table;
  build_pair_table<Dim>(box, cp.a, x.data(), V.data(), n, list, cache, corrected, table);

  double worst_sum = 0.0, worst_linear = 0.0;
  long bad_mirror = 0, unsorted = 0;
  for (Index q = 0; q < n; ++q) {
    Vec<Dim> sum = Vec<Dim>::Zero();
    Mat<Dim> lin = Mat<Dim>::Zero();
    for (Index s = list.offsets[q]; s < list.offsets[q + 1]; ++s) {
      const Index j = list.indices[s];
      if (s > list.offsets[q] && list.indices[s - 1] >= j) ++unsorted;
      const Index t = table.mirror[s];
      if (t < list.offsets[j] || t >= list.offsets[j + 1] || list.indices[t] != q ||
          table.mirror[t] != s)
        ++bad_mirror;
      sum += table.G[s];
      lin += (x[j] - x[q]) * table.G[s].transpose();
    }
    worst_sum = std::max(worst_sum, sum.norm() * dx);
    worst_linear = std::max(worst_linear, (lin - Mat<Dim>::Identity()).norm());
  }
  CHECK(unsorted == 0);
  CHECK(bad_mirror == 0);
  CHECK(worst_sum < 1e-12);
  if (corrected || regularization == 0.0) {
    CHECK(worst_linear < 1e-12);
  } else {
    // Without the correction ε leaves an error of its own size (docs/design.md §1).
    CHECK(worst_linear > 1e-5);
  }
}

}  // namespace

int main() {
  for (bool corrected : {false, true})
    for (double eps : {0.0, 1e-3}) {
      check_table<2>(eps, corrected);
      check_table<3>(eps, corrected);
    }
  return mlsrk::test::report("test_pair_table");
}
