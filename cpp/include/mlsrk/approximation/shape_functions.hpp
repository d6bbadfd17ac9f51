#pragma once
// N_i(x) and ∇N_i(x) at arbitrary evaluation points for a given particle set, in CSR
// form (one row per point). This is the public "look at the approximation" entry point;
// the solver uses the cached correction and shape_pair directly.
#include <vector>

#include "mlsrk/approximation/correction.hpp"

namespace mlsrk {

template <int Dim>
struct ShapeFunctionTable {
  NeighborList rows;                 // row q: particles inside the support of point q
  std::vector<double> values;        // N_i(x_q), nnz
  std::vector<Vec<Dim>> gradients;   // ∇N_i(x_q), nnz
  std::vector<std::uint8_t> guarded; // per point: 1 where the conditioning guard acted
};

template <int Dim>
void evaluate_shape_functions(const CorrectionParams& p, const PeriodicBox<Dim>& box,
                              const Vec<Dim>* points, Index point_count, const Vec<Dim>* x,
                              const double* V, Index particle_count, ShapeFunctionTable<Dim>& out);

}  // namespace mlsrk
