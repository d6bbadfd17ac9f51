#pragma once
// The pair table: every neighbor-list entry's shape function and gradient, evaluated once
// per step right after the correction, and read by every later gather (momentum through
// the mirrored entry, velocity gradient, velocity filter).
//
// Entry s of row q (evaluation point x_q, neighbor j) holds
//   N[s] = N_j(x_q),   G[s] = ∇N_j(x_q)   (docs/design.md §1–2),
// and mirror[s], the entry of row j whose neighbor is q (the list is symmetric), so that
// the force on particle i, f_i = −Σ_j σ_j ∇N_i(x_j) V_j, is a gather over row i that
// reads G[mirror[s]].
//
// Linear-gradient correction: G is multiplied by A_q⁻ᵀ, A_q = Σ_j (x_j − x_q) ⊗ ∇N_j(x_q),
// so that Σ_j (x_j − x_q) ⊗ G_j = I exactly at every point while Σ_j G_j = 0 still holds
// (a gradient correction in the sense of Bonet & Lok 1999, CMAME 180). With ε > 0 or the
// conditioning guard acting, A_q differs from I by O(ε); without the correction the
// internal forces of a symmetric stress carry a net torque of that size (angular momentum
// drifted 4e-4–3e-2 per 1000 steps on a tumbling body), with it they carry none.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "mlsrk/approximation/correction.hpp"

namespace mlsrk {

template <int Dim>
struct PairTable {
  std::vector<double> N;           // N_j(x_q), one per entry
  std::vector<Vec<Dim>> G;         // corrected ∇N_j(x_q)
  std::vector<std::int64_t> mirror;  // entry (j, q) for entry (q, j); −1 if j has no row
  // The kernel value Φ((x_j − x_q)/a) per entry, filled by correct_and_tabulate only when
  // keep_kernel is set (the velocity filter's pair weights read it; 8 bytes per entry).
  bool keep_kernel = false;
  std::vector<double> phi;
  // Per-thread cursors of the mirror sweep (fused_correction.cpp), kept between steps.
  std::vector<std::vector<std::int64_t>> cursors;
};

// Sorts every row of the list by neighbor index (in parallel; deterministic), so that
// the mirror of an entry is found by bisection and gathers run in storage order.
void sort_neighbor_rows(NeighborList& list);

// Entry of row j whose neighbor is q, or −1 (j has no row, or q is not in it). Row j is
// sorted, so q is found by bisection (j has a row iff j < rows).
inline std::int64_t mirror_entry(const NeighborList& list, Index rows, Index q, Index j) {
  if (j >= rows) return -1;
  const auto first = list.indices.begin() + list.offsets[j];
  const auto last = list.indices.begin() + list.offsets[j + 1];
  const auto it = std::lower_bound(first, last, static_cast<std::int32_t>(q));
  return (it != last && *it == q) ? list.offsets[j] + (it - first) : -1;
}

// T = A⁻ᵀ, or the transposed pseudo-inverse over singular values above 0.8 where A is
// far from I (see build_pair_table): G ← T G is the linear-gradient correction.
template <int Dim>
Mat<Dim> linear_gradient_transform(const Mat<Dim>& A);

// Fills `table` for the first `rows` rows of `list` (sorted) at the points x with
// volumes V, from the correction cached at those points.
template <int Dim>
void build_pair_table(const PeriodicBox<Dim>& box, double a, const Vec<Dim>* x, const double* V,
                      Index rows, const NeighborList& list, const CorrectionCache<Dim>& cache,
                      bool linear_gradient_correction, PairTable<Dim>& table);

}  // namespace mlsrk
