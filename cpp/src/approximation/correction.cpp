#include "mlsrk/approximation/correction.hpp"
#include "mlsrk/core/parallel.hpp"

namespace mlsrk {

template <int Dim>
void compute_correction(const CorrectionParams& p, const PeriodicBox<Dim>& box,
                        const Vec<Dim>* queries, Index query_count, const Vec<Dim>* x,
                        const double* V, const NeighborList& neighbors, CorrectionCache<Dim>& out) {
  out.resize(query_count);
  const double inv_a = 1.0 / p.a;
#pragma omp parallel for schedule(static) if (parallel_rows(query_count))
  for (Index q = 0; q < query_count; ++q) {
    const Vec<Dim> xq = queries[q];
    auto for_each = [&](auto&& g) {
      for (Index s = neighbors.offsets[q]; s < neighbors.offsets[q + 1]; ++s) {
        const Index j = neighbors.indices[s];
        g(Vec<Dim>(box.displacement(xq, x[j]) * inv_a), V[j]);
      }
    };
    out.guarded[q] = correct_at<Dim>(p, for_each, out.b[q], out.db[q]) ? 1 : 0;
  }
}

template void compute_correction<2>(const CorrectionParams&, const PeriodicBox<2>&, const Vec<2>*,
                                    Index, const Vec<2>*, const double*, const NeighborList&,
                                    CorrectionCache<2>&);
template void compute_correction<3>(const CorrectionParams&, const PeriodicBox<3>&, const Vec<3>*,
                                    Index, const Vec<3>*, const double*, const NeighborList&,
                                    CorrectionCache<3>&);

}  // namespace mlsrk
