#pragma once
// One piece of a domain-decomposed run (docs/distributed.md, python/mlsrk/distributed.py).
// The core knows nothing of MPI: a solver that runs one piece is told which of its rows are
// its own (the first `owned`; the rest are a halo copied from the neighbouring pieces, whose
// outer rows go stale within the step) and is given the few global operations a step
// needs as callbacks, which the Python driver implements with MPI allreduces:
//
// - sum / max: in place, element by element, over every piece (the Coulomb friction
//   patches' impulses and masses, the momentum projections' per-component sums, the
//   shifting's U_max);
// - components: turns the local labels of the connected components (−1 stays −1) into
//   global ones, in place, and returns the global count: a body split over pieces is one
//   component, and the projections act per component (momentum_projection.hpp);
// - refresh: overwrites the halo rows' entries of a per-row array (rows × width doubles,
//   row-major) with their owners' values. The thick halo holds the state at the step's
//   start; the implicit solve (implicit_step.hpp) applies its operator to vectors that
//   change every iteration, whose neighbours' entries must be the owners' current ones.
//
// Sums over particles run over the owned rows only; every row is then updated with the
// global result. A default Partition (owned < 0) is the single-process solver.
#include <functional>
#include <vector>

#include "mlsrk/core/types.hpp"

namespace mlsrk {

struct Partition {
  Index owned = -1;  // rows [0, owned) are this piece's; −1: all rows, no callbacks
  std::function<void(std::vector<double>&)> sum;
  std::function<void(std::vector<double>&)> max;
  std::function<Index(std::vector<Index>&, Index)> components;
  std::function<void(double* values, Index rows, int width)> refresh;

  bool active() const { return owned >= 0; }
  // Rows whose sums count: the owned rows, or all n.
  Index rows(Index n) const { return active() ? std::min(owned, n) : n; }
  void global_sum(std::vector<double>& v) const {
    if (active() && sum) sum(v);
  }
  void global_max(std::vector<double>& v) const {
    if (active() && max) max(v);
  }
  // The halo rows of v take their owners' values (nothing in one process).
  template <int Dim>
  void refresh_halo(std::vector<Vec<Dim>>& v) const {
    static_assert(sizeof(Vec<Dim>) == Dim * sizeof(double), "Vec<Dim> rows are packed doubles");
    if (active() && refresh) refresh(v.data()->data(), static_cast<Index>(v.size()), Dim);
  }
};

// Packs fixed-size Eigen values (and doubles) into one flat buffer for a reduction and
// back, so that one callback carries every sum of a pass.
template <class T>
void pack_values(const std::vector<T>& v, std::vector<double>& out) {
  if constexpr (std::is_arithmetic_v<T>) {
    out.insert(out.end(), v.begin(), v.end());
  } else {
    for (const auto& x : v) out.insert(out.end(), x.data(), x.data() + x.size());
  }
}

template <class T>
size_t unpack_values(const std::vector<double>& in, size_t at, std::vector<T>& v) {
  if constexpr (std::is_arithmetic_v<T>) {
    for (auto& x : v) x = static_cast<T>(in[at++]);
  } else {
    for (auto& x : v)
      for (Eigen::Index k = 0; k < x.size(); ++k) x.data()[k] = in[at++];
  }
  return at;
}

// Sums each of the vectors over the pieces of a distributed run in one reduction (nothing
// when the run is in one process).
template <class... Ts>
void sum_over_pieces(const Partition& part, std::vector<Ts>&... vs) {
  if (!part.active()) return;
  std::vector<double> buf;
  (pack_values(vs, buf), ...);
  part.global_sum(buf);
  size_t at = 0;
  ((at = unpack_values(buf, at, vs)), ...);
}

}  // namespace mlsrk
