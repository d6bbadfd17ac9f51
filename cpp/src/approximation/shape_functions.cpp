#include "mlsrk/approximation/shape_functions.hpp"
#include "mlsrk/core/parallel.hpp"

namespace mlsrk {

template <int Dim>
void evaluate_shape_functions(const CorrectionParams& p, const PeriodicBox<Dim>& box,
                              const Vec<Dim>* points, Index point_count, const Vec<Dim>* x,
                              const double* V, Index particle_count, ShapeFunctionTable<Dim>& out) {
  const double support = kKernelSupport * p.a;
  NeighborGrid<Dim> grid;
  grid.build(x, particle_count, 0.5 * support, box);  // 5^d cells of side a per query
  build_neighbor_list(grid, points, point_count, support, out.rows);
  CorrectionCache<Dim> cache;
  compute_correction(p, box, points, point_count, x, V, out.rows, cache);
  out.guarded = cache.guarded;
  out.values.resize(static_cast<size_t>(out.rows.nnz()));
  out.gradients.resize(static_cast<size_t>(out.rows.nnz()));
  const double inv_a = 1.0 / p.a;
#pragma omp parallel for schedule(static) if (parallel_rows(point_count))
  for (Index q = 0; q < point_count; ++q) {
    for (Index s = out.rows.offsets[q]; s < out.rows.offsets[q + 1]; ++s) {
      const Index i = out.rows.indices[s];
      const Vec<Dim> r = box.displacement(points[q], x[i]) * inv_a;
      out.values[s] = shape_pair<Dim>(cache.b[q], cache.db[q], r, V[i], inv_a, out.gradients[s]);
    }
  }
}

template void evaluate_shape_functions<2>(const CorrectionParams&, const PeriodicBox<2>&,
                                          const Vec<2>*, Index, const Vec<2>*, const double*,
                                          Index, ShapeFunctionTable<2>&);
template void evaluate_shape_functions<3>(const CorrectionParams&, const PeriodicBox<3>&,
                                          const Vec<3>*, Index, const Vec<3>*, const double*,
                                          Index, ShapeFunctionTable<3>&);

}  // namespace mlsrk
