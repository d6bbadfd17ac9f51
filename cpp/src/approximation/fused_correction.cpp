#include "mlsrk/approximation/fused_correction.hpp"
#include "mlsrk/core/parallel.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace mlsrk {

namespace {

// One row's pairs, struct of arrays, padded with zero-weight entries to a multiple of
// kLanes: h[0] = 1 and h[1 + k] = r_k = (x_j − x_q)_k / a (the linear basis), w = Φ V,
// gw[k] = ∂_kΦ V, d = x_j − x_q, g = ∇N before the linear-gradient correction, phi = Φ.
template <int Dim>
struct RowBuffer {
  std::vector<double> h[Dim + 1], w, gw[Dim], d[Dim], g[Dim], phi;
  void reserve(int n) {
    if (static_cast<int>(w.size()) >= n) return;
    const size_t m = static_cast<size_t>(2 * n);
    for (auto& v : h) v.resize(m);
    w.resize(m);
    phi.resize(m);
    for (int k = 0; k < Dim; ++k) {
      gw[k].resize(m);
      d[k].resize(m);
      g[k].resize(m);
    }
  }
};

// The moment sums of correct_at, msum = Σ h hᵀ Φ V and gsum[k] = Σ h hᵀ ∂_kΦ V (packed
// upper triangles), over `padded` entries in kLanes partial sums each (see the header).
// One sweep over the entries with every partial sum live (the loops over the matrix
// entries unroll, the accumulators stay in registers): a sweep per sum cost 3x more on
// the 9–16-entry rows of a = Δx.
template <int Dim>
inline void moment_sums(const RowBuffer<Dim>& buf, int padded, double* msum, double (*gsum)[kMomentPacked<Dim>]) {
  constexpr int B = Dim + 1;
  constexpr int P = kMomentPacked<Dim>;
  double am[P][kLanes] = {}, ag[Dim][P][kLanes] = {};
  const double* h[B];
  for (int i = 0; i < B; ++i) h[i] = buf.h[i].data();
  const double* w = buf.w.data();
  const double* gw[Dim];
  for (int k = 0; k < Dim; ++k) gw[k] = buf.gw[k].data();
  for (int e0 = 0; e0 < padded; e0 += kLanes) {
    int s = 0;
#pragma GCC unroll 4
    for (int i = 0; i < B; ++i)
#pragma GCC unroll 4
      for (int j = i; j < B; ++j, ++s)
#pragma GCC unroll 4
        for (int l = 0; l < kLanes; ++l) {
          const double hh = h[i][e0 + l] * h[j][e0 + l];
          am[s][l] += w[e0 + l] * hh;
#pragma GCC unroll 3
          for (int k = 0; k < Dim; ++k) ag[k][s][l] += gw[k][e0 + l] * hh;
        }
  }
  for (int s = 0; s < P; ++s) {
    msum[s] = (am[s][0] + am[s][1]) + (am[s][2] + am[s][3]);
    for (int k = 0; k < Dim; ++k) gsum[k][s] = (ag[k][s][0] + ag[k][s][1]) + (ag[k][s][2] + ag[k][s][3]);
  }
}

// h, w = Φ V and gw = ∇_rΦ V for the first `padded` entries of buf, from d and V (in w).
// Written as separate straight loops over arrays so that the compiler vectorizes them.
template <int Dim>
inline void kernel_rows(RowBuffer<Dim>& buf, int padded, double inv_a) {
  double* __restrict w = buf.w.data();
  double* __restrict phis = buf.phi.data();
  for (int e = 0; e < padded; ++e) buf.h[0][e] = 1.0;
  double* b[Dim];
  double* db[Dim];
  for (int k = 0; k < Dim; ++k) {
    // gw[k] and g[k] hold B(r_k) and B'(r_k) until the products below.
    const double* __restrict d = buf.d[k].data();
    double* __restrict h = buf.h[k + 1].data();
    double* __restrict bk = buf.gw[k].data();
    double* __restrict dbk = buf.g[k].data();
    for (int e = 0; e < padded; ++e) {
      const double r = d[e] * inv_a;
      h[e] = r;
      bk[e] = bspline3(r);
      dbk[e] = bspline3_derivative(r);
    }
    b[k] = bk;
    db[k] = dbk;
  }
  // Φ = Π_k B(r_k), ∂_kΦ = B'(r_k) Π_{l≠k} B(r_l) (kernel_value_gradient).
  for (int e = 0; e < padded; ++e) {
    double bl[Dim], g[Dim];
    for (int k = 0; k < Dim; ++k) bl[k] = b[k][e];
    double phi = 1.0;
    for (int k = 0; k < Dim; ++k) phi *= bl[k];
    for (int k = 0; k < Dim; ++k) {
      g[k] = db[k][e];
      for (int l = 0; l < Dim; ++l)
        if (l != k) g[k] *= bl[l];
    }
    const double V = w[e];
    phis[e] = phi;
    w[e] = phi * V;
    for (int k = 0; k < Dim; ++k) b[k][e] = g[k] * V;  // gw[k]
  }
}

// mirror[s] for every entry s of the first `rows` rows (step 5 of correct_and_tabulate).
void fill_mirrors(const NeighborList& list, Index rows, std::int64_t* mirror,
                  std::vector<std::vector<Index>>& cursors) {
#pragma omp parallel if (parallel_rows(rows))
  {
    const ThreadBlock block(rows);
#pragma omp single
    if (cursors.size() < static_cast<size_t>(block.threads)) cursors.resize(static_cast<size_t>(block.threads));
    // (the single's barrier: every thread sees the resized list)
    const Index q0 = block.begin, q1 = block.end;
    // The rows j this block's entries meet, as a window [lo, hi] of cursors (−1: not
    // started); neighbours lie a few cell rows away in the cell-ordered storage.
    Index lo = rows, hi = -1;
    for (Index s = list.offsets[q0]; s < list.offsets[q1]; ++s) {
      const Index j = list.indices[s];
      if (j < rows) {
        lo = std::min(lo, j);
        hi = std::max(hi, j);
      }
    }
    std::vector<Index>& cursor = cursors[static_cast<size_t>(block.thread)];
    cursor.assign(static_cast<size_t>(std::max<Index>(hi - lo + 1, 0)), -1);
    for (Index q = q0; q < q1; ++q)
      for (Index s = list.offsets[q]; s < list.offsets[q + 1]; ++s) {
        const Index j = list.indices[s];
        if (j >= rows) {
          mirror[s] = -1;
          continue;
        }
        Index& t = cursor[static_cast<size_t>(j - lo)];
        if (t < 0) {  // row j's first entry at or past q0: most rows start there
          const auto first = list.indices.begin() + list.offsets[j];
          const auto last = list.indices.begin() + list.offsets[j + 1];
          t = first == last || *first >= q0
                  ? list.offsets[j]
                  : list.offsets[j] + (std::lower_bound(first, last, static_cast<std::int32_t>(q0)) - first);
        }
        if (t < list.offsets[j + 1] && list.indices[t] == q) {
          mirror[s] = t;
          ++t;
        } else {
          mirror[s] = mirror_entry(list, rows, q, j);
        }
      }
  }
}

}  // namespace

template <int Dim>
void correct_and_tabulate(const CorrectionParams& p, const PeriodicBox<Dim>& box, const Vec<Dim>* x,
                          const double* V, Index rows, const NeighborList& list,
                          bool linear_gradient_correction, CorrectionCache<Dim>& cache,
                          PairTable<Dim>& table) {
  static_assert(kLanes == 4, "moment_sums combines four lanes");
  constexpr int B = Dim + 1;
  constexpr int P = kMomentPacked<Dim>;
  cache.resize(rows);
  const Index nnz = list.offsets[rows];
  table.N.resize(static_cast<size_t>(nnz));
  table.G.resize(static_cast<size_t>(nnz));
  table.mirror.resize(static_cast<size_t>(nnz));
  if (table.keep_kernel) table.phi.resize(static_cast<size_t>(nnz));
  const double inv_a = 1.0 / p.a;
#pragma omp parallel if (parallel_rows(rows))
  {
    RowBuffer<Dim> buf;
#pragma omp for schedule(static)
    for (Index q = 0; q < rows; ++q) {
      const Index begin = list.offsets[q];
      const int len = static_cast<int>(list.offsets[q + 1] - begin);
      const int padded = (len + kLanes - 1) / kLanes * kLanes;
      buf.reserve(padded);
      const Vec<Dim> xq = x[q];
      // 1. Offsets (a gather), then kernel value and gradient once per pair over the
      //    struct of arrays (kernel.hpp, branch-free: this loop vectorizes).
      for (int e = 0; e < len; ++e) {
        const Index j = list.indices[begin + e];
        const Vec<Dim> d = box.displacement(xq, x[j]);
        for (int k = 0; k < Dim; ++k) buf.d[k][e] = d[k];
        buf.w[e] = V[j];
      }
      for (int e = len; e < padded; ++e) {  // zero-weight padding adds exact zeros
        for (int k = 0; k < Dim; ++k) buf.d[k][e] = 0.0;
        buf.w[e] = 0.0;
      }
      kernel_rows<Dim>(buf, padded, inv_a);
      if (table.keep_kernel) std::copy(buf.phi.begin(), buf.phi.begin() + len, table.phi.begin() + begin);
      // 2. Moment sums Σ h hᵀ Φ V and Σ h hᵀ ∂_kΦ V (correct_at), then b and ∂b.
      double msum[P], gsum[Dim][P];
      moment_sums<Dim>(buf, padded, msum, gsum);
      BasisVec<Dim>& b = cache.b[q];
      BasisJac<Dim>& db = cache.db[q];
      cache.guarded[q] = solve_correction<Dim>(p, msum, gsum, MomentSolve::Cholesky, b, db) ? 1 : 0;
      // 3. N and ∇N from the same values (shape_pair):
      //    N = (b·h) Φ V,  ∇N = [(∂b)ᵀh − b_{1..d}/a] Φ V − (b·h) ∇_rΦ V / a.
      double c[B], dc[B][Dim];
      for (int i = 0; i < B; ++i) {
        c[i] = b[i];
        for (int k = 0; k < Dim; ++k) dc[i][k] = db(i, k);
      }
      double tail[Dim];
      for (int k = 0; k < Dim; ++k) tail[k] = inv_a * b[k + 1];
      double* N = table.N.data() + begin;
      for (int e = 0; e < len; ++e) {
        double bh = c[0];
        for (int l = 1; l < B; ++l) bh += c[l] * buf.h[l][e];
        const double bh_a = bh * inv_a;
        for (int k = 0; k < Dim; ++k) {
          double gk = dc[0][k];
          for (int l = 1; l < B; ++l) gk += dc[l][k] * buf.h[l][e];
          buf.g[k][e] = (gk - tail[k]) * buf.w[e] - bh_a * buf.gw[k][e];
        }
        N[e] = bh * buf.w[e];
      }
      // 4. Linear-gradient correction G ← A⁻ᵀ G, A = Σ (x_j − x_q) ⊗ ∇N_j (pair_table.hpp).
      Mat<Dim> T = Mat<Dim>::Identity();
      if (linear_gradient_correction) {
        for (int e = len; e < padded; ++e)
          for (int k = 0; k < Dim; ++k) buf.g[k][e] = 0.0;
        Mat<Dim> A;
        for (int m = 0; m < Dim; ++m)
          for (int k = 0; k < Dim; ++k) {
            double acc[kLanes] = {};
            for (int e0 = 0; e0 < padded; e0 += kLanes)
              for (int l = 0; l < kLanes; ++l) acc[l] += buf.d[m][e0 + l] * buf.g[k][e0 + l];
            A(m, k) = (acc[0] + acc[1]) + (acc[2] + acc[3]);
          }
        T = linear_gradient_transform<Dim>(A);
      }
      Vec<Dim>* G = table.G.data() + begin;
      for (int e = 0; e < len; ++e) {
        Vec<Dim> g;
        for (int k = 0; k < Dim; ++k) g[k] = buf.g[k][e];
        G[e] = linear_gradient_correction ? Vec<Dim>(T * g) : g;
      }
    }
  }
  // 5. Mirrored entries: the transpose of the sorted list by a cursor per row: visiting
  //    rows q in increasing order, the entries (j, q) of a symmetric list's row j come up
  //    in their storage order, so entry (q, j) mirrors the next entry of row j. One
  //    O(nnz) sweep with local accesses; a bisection per entry cost about 10× more here
  //    (a dependent cache miss per step). In parallel, each thread sweeps a static block
  //    of rows [q0, q1) with cursors of its own, each started where row j's entries
  //    reach q0 (a bisection, once per row j the block meets). Where a cursor does not
  //    point at q (a list that is not symmetric) the entry falls back to the bisection.
  //    Either way mirror[s] is the position of q in row j, or −1: the same for any
  //    thread count.
  fill_mirrors(list, rows, table.mirror.data(), table.cursors);
}

template void correct_and_tabulate<2>(const CorrectionParams&, const PeriodicBox<2>&, const Vec<2>*,
                                      const double*, Index, const NeighborList&, bool,
                                      CorrectionCache<2>&, PairTable<2>&);
template void correct_and_tabulate<3>(const CorrectionParams&, const PeriodicBox<3>&, const Vec<3>*,
                                      const double*, Index, const NeighborList&, bool,
                                      CorrectionCache<3>&, PairTable<3>&);

}  // namespace mlsrk
