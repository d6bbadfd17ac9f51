#pragma once
// The correction and the pair table in one pass (issue 13): per row, the kernel value and
// gradient of every pair are computed once and kept in a small per-thread buffer (struct
// of arrays), the moment sums of correct_at are accumulated from it in fixed blocks of
// kLanes entries, M is solved by LDLᵀ, and N/∇N of every entry are built from the same
// buffer. Same results as compute_correction + build_pair_table up to round-off (the sums
// are taken in another order; cpp/tests/approximation/test_fused_correction.cpp checks
// 1e-13), and, like them, independent of the thread count: a row's sums never cross
// threads.
//
// The blocked sums keep kLanes partial sums per moment entry, entry e going to lane
// e mod kLanes, combined in a fixed order at the end: the compiler vectorizes the lanes
// without -ffast-math (it may not reassociate one running sum), and which entry goes to
// which partial sum does not depend on the vector width the compiler picked.
#include "mlsrk/approximation/correction.hpp"
#include "mlsrk/approximation/pair_table.hpp"

namespace mlsrk {

inline constexpr int kLanes = 4;

// Fills `cache` (b, ∂b, guard flags) and `table` for the first `rows` rows of `list`
// (sorted, symmetric), whose points are x[0, rows); neighbors index x and V.
template <int Dim>
void correct_and_tabulate(const CorrectionParams& p, const PeriodicBox<Dim>& box, const Vec<Dim>* x,
                          const double* V, Index rows, const NeighborList& list,
                          bool linear_gradient_correction, CorrectionCache<Dim>& cache,
                          PairTable<Dim>& table);

}  // namespace mlsrk
