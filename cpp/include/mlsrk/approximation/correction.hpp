#pragma once
// MLSRK correction (docs/design.md §1): moment matrix M(x), coefficient b = M⁻¹h(0) and its
// derivative ∂b/∂x_k = −M⁻¹(∂M/∂x_k)b, cached per evaluation point so that every later
// pass evaluates N_i and ∇N_i in one gather loop (see shape_pair below).
#include <limits>
#include <vector>

#include "mlsrk/approximation/kernel.hpp"
#include "mlsrk/approximation/neighbor_grid.hpp"
#include "mlsrk/core/periodic_box.hpp"
#include "mlsrk/core/types.hpp"

namespace mlsrk {

struct CorrectionParams {
  double a = 1.0;               // kernel scale (length)
  double regularization = 1e-3; // ε of M_r = ε a^d diag(0, 1, ..., 1)
  // Conditioning guard: where the neighborhood's offset covariance (Schur complement of
  // M₀₀, in units of a²) has an eigenvalue below `guard`, extra regularization ramps in
  // smoothly, (1 − λ/guard)² · guard · M₀₀. Healthy neighborhoods (λ ≈ 0.1–0.3) never
  // see it, so ε = 0 stays exactly linear there, while collinear, coplanar and isolated
  // neighborhoods stay finite. 0 disables it.
  double guard = 1e-3;
};

template <int Dim>
struct CorrectionCache {
  std::vector<BasisVec<Dim>> b;
  std::vector<BasisJac<Dim>> db;
  std::vector<std::uint8_t> guarded;  // 1 where the conditioning guard acted
  void resize(Index n) {
    b.resize(static_cast<size_t>(n));
    db.resize(static_cast<size_t>(n));
    guarded.resize(static_cast<size_t>(n));
  }
};

// LDLᵀ of a small symmetric matrix, fully unrolled (B is 3 or 4): M = L D Lᵀ with L unit
// lower triangular. Returns false where a pivot is not positive and finite.
template <int B>
inline bool ldlt_factor(const Eigen::Matrix<double, B, B>& M, Eigen::Matrix<double, B, B>& L,
                        Eigen::Matrix<double, B, 1>& D) {
  for (int j = 0; j < B; ++j) {
    double d = M(j, j);
    for (int k = 0; k < j; ++k) d -= L(j, k) * L(j, k) * D[k];
    if (!(d > 0.0) || !(d < std::numeric_limits<double>::infinity())) return false;
    D[j] = d;
    for (int i = j + 1; i < B; ++i) {
      double v = M(i, j);
      for (int k = 0; k < j; ++k) v -= L(i, k) * L(j, k) * D[k];
      L(i, j) = v / d;
    }
  }
  return true;
}

template <int B>
inline Eigen::Matrix<double, B, 1> ldlt_solve(const Eigen::Matrix<double, B, B>& L,
                                              const Eigen::Matrix<double, B, 1>& D,
                                              Eigen::Matrix<double, B, 1> y) {
  for (int i = 1; i < B; ++i)
    for (int k = 0; k < i; ++k) y[i] -= L(i, k) * y[k];
  for (int i = 0; i < B; ++i) y[i] /= D[i];
  for (int i = B - 2; i >= 0; --i)
    for (int k = i + 1; k < B; ++k) y[i] -= L(k, i) * y[k];
  return y;
}

// Packed upper triangle of the symmetric (Dim+1)×(Dim+1) sums of correct_at.
template <int Dim>
inline constexpr int kMomentPacked = (Dim + 1) * (Dim + 2) / 2;

// How the moment matrix is solved. PivotedLU is the reference; Cholesky (LDLᵀ, unrolled,
// no pivoting) is what the fused pass uses: M is symmetric positive definite wherever a
// neighbor is inside the support and ε > 0 or the guard is on, and LDLᵀ is backward
// stable there like LU (a cofactor inverse is not, see solve_correction). Where a pivot
// is not positive (ε = 0 and no guard on a degenerate neighborhood) it falls back to LU.
enum class MomentSolve { PivotedLU, Cholesky };

// b and ∂b at one point from the moment sums msum = Σ h hᵀ Φ V and gsum[k] = Σ h hᵀ ∂_kΦ V
// (packed upper triangles, r = (x_i − x)/a). Returns whether the guard acted.
template <int Dim>
bool solve_correction(const CorrectionParams& p, const double* msum, const double (*gsum)[kMomentPacked<Dim>],
                      MomentSolve solve, BasisVec<Dim>& b, BasisJac<Dim>& db);

// b and ∂b at one point, from its neighbor offsets r_i = (x_i − x)/a and volumes V_i.
// `for_each` must call its argument as g(r_i, V_i) for every neighbor.
template <int Dim, class ForEach>
inline bool correct_at(const CorrectionParams& p, ForEach&& for_each, BasisVec<Dim>& b,
                       BasisJac<Dim>& db, MomentSolve solve = MomentSolve::PivotedLU) {
  constexpr int B = Dim + 1;
  constexpr int kPacked = kMomentPacked<Dim>;  // upper triangle of a symmetric B×B matrix
  // ∂M/∂x_k = −(1/a)[e'_k M₀ᵀ + M₀ e'_kᵀ + Σ h hᵀ ∂_{r_k}Φ V], M₀ = M e₀ = Σ h Φ V, so
  // per pair only the symmetric sums Σ h hᵀ Φ V and Σ h hᵀ ∂_kΦ V are accumulated.
  double msum[kPacked] = {};
  double gsum[Dim][kPacked] = {};
  for_each([&](const Vec<Dim>& r, double V) {
    Vec<Dim> grad;
    const double phi = kernel_value_gradient<Dim>(r, grad);
    if (phi == 0.0) return;
    double h[B];
    h[0] = 1.0;
    for (int k = 0; k < Dim; ++k) h[k + 1] = r[k];
    const double w = phi * V;
    double gw[Dim];
    for (int k = 0; k < Dim; ++k) gw[k] = grad[k] * V;
    int s = 0;
    for (int i = 0; i < B; ++i)
      for (int j = i; j < B; ++j, ++s) {
        const double hh = h[i] * h[j];
        msum[s] += w * hh;
        for (int k = 0; k < Dim; ++k) gsum[k][s] += gw[k] * hh;
      }
  });
  return solve_correction<Dim>(p, msum, gsum, solve, b, db);
}

template <int Dim>
bool solve_correction(const CorrectionParams& p, const double* msum, const double (*gsum)[kMomentPacked<Dim>],
                      MomentSolve solve, BasisVec<Dim>& b, BasisJac<Dim>& db) {
  using Moment = MomentMat<Dim>;
  constexpr int B = Dim + 1;
  const double inv_a = 1.0 / p.a;
  Moment M, dM[Dim];
  {
    int s = 0;
    for (int i = 0; i < B; ++i)
      for (int j = i; j < B; ++j, ++s) {
        M(i, j) = M(j, i) = msum[s];
        for (int k = 0; k < Dim; ++k) dM[k](i, j) = dM[k](j, i) = -inv_a * gsum[k][s];
      }
  }
  for (int k = 0; k < Dim; ++k) {
    dM[k].row(k + 1) -= inv_a * M.row(0);
    dM[k].col(k + 1) -= inv_a * M.col(0);
  }
  if (!(M(0, 0) > 0.0)) {  // no neighbor inside the support
    b.setZero();
    db.setZero();
    return false;
  }
  double ad = 1.0;
  for (int k = 0; k < Dim; ++k) ad *= p.a;
  for (int k = 1; k <= Dim; ++k) M(k, k) += p.regularization * ad;

  bool guarded = false;
  const double m00 = M(0, 0);
  const Vec<Dim> m = M.template block<Dim, 1>(1, 0);
  const Mat<Dim> C = M.template block<Dim, Dim>(1, 1) - m * m.transpose() / m00;
  // Cheap exit for healthy neighborhoods: for positive definite C (leading minors > 0),
  // λ_min ≥ det C / (tr C)^{d−1}, so the eigenvalue solve is needed only when that bound
  // is below the guard threshold.
  double tr_pow = 1.0;
  for (int k = 1; k < Dim; ++k) tr_pow *= C.trace();
  const double det = C.determinant();
  const bool definite = C(0, 0) > 0.0 && (Dim == 2 || C(0, 0) * C(1, 1) - C(0, 1) * C(1, 0) > 0.0) && det > 0.0;
  const bool maybe_guarded = !(definite && det > p.guard * m00 * tr_pow);
  if (p.guard > 0.0 && maybe_guarded) {
    Eigen::SelfAdjointEigenSolver<Mat<Dim>> eig;
    eig.computeDirect(C, Eigen::EigenvaluesOnly);
    const double t = eig.eigenvalues()[0] / (p.guard * m00);
    if (t < 1.0) {
      const double s = t > 0.0 ? (1.0 - t) * (1.0 - t) : 1.0;
      for (int k = 1; k <= Dim; ++k) M(k, k) += s * p.guard * m00;
      guarded = true;
      // The guard term g(x) = s(t) guard M₀₀ depends on x, so ∂M/∂x_k gets ∂g/∂x_k on the
      // linear diagonal (else ∇N is not the derivative of N where the guard acts):
      //   ∂g = s guard ∂M₀₀ + s'(t) (∂λ − t guard ∂M₀₀),  t = λ/(guard M₀₀),
      //   ∂λ = vᵀ ∂C v (v the unit eigenvector of λ = λ_min(C); where λ_min is repeated
      //   this is one of its directional derivatives),
      //   ∂C = ∂M₁₁ − (∂m mᵀ + m ∂mᵀ)/M₀₀ + m mᵀ ∂M₀₀/M₀₀².
      // Column 0 of ∂M is untouched, so Σ∇N = 0 still holds exactly.
      const double ds = t > 0.0 ? -2.0 * (1.0 - t) : 0.0;
      Vec<Dim> v = Vec<Dim>::Zero();
      if (ds != 0.0) {
        eig.computeDirect(C, Eigen::ComputeEigenvectors);
        v = eig.eigenvectors().col(0);
      }
      for (int k = 0; k < Dim; ++k) {
        const double dm00 = dM[k](0, 0);
        double dg = s * p.guard * dm00;
        if (ds != 0.0) {
          const Vec<Dim> dm = dM[k].template block<Dim, 1>(1, 0);
          const Mat<Dim> dC = dM[k].template block<Dim, Dim>(1, 1) -
                              (dm * m.transpose() + m * dm.transpose()) / m00 +
                              (dm00 / (m00 * m00)) * (m * m.transpose());
          dg += ds * (v.dot(dC * v) - t * p.guard * dm00);
        }
        for (int j = 1; j <= Dim; ++j) dM[k](j, j) += dg;
      }
    }
  }
  // Backward-stable LU solves rather than M.inverse(): Eigen inverts fixed 3×3 and 4×4
  // matrices by cofactors, which is not backward stable: the error of Σ∇N = 0 grew like
  // cond(M)² u instead of cond(M) u (4e-8 instead of 1e-12 at a boundary point with
  // cond(M) ≈ 1e4).
  if (solve == MomentSolve::Cholesky) {
    Moment L;  // unit lower triangle (strictly lower part used) and the pivots D
    BasisVec<Dim> D;
    if (ldlt_factor<B>(M, L, D)) {
      b = ldlt_solve<B>(L, D, BasisVec<Dim>::Unit(0));  // M⁻¹ h(0), h(0) = e₀
      for (int k = 0; k < Dim; ++k) db.col(k) = -ldlt_solve<B>(L, D, BasisVec<Dim>(dM[k] * b));
      return guarded;
    }
  }
  const Eigen::PartialPivLU<Moment> lu(M);
  b = lu.solve(BasisVec<Dim>::Unit(0));  // M⁻¹ h(0), h(0) = e₀
  for (int k = 0; k < Dim; ++k) db.col(k) = -lu.solve(dM[k] * b);
  return guarded;
}

// N_i(x) and ∇N_i(x) (docs/design.md §1) for a particle i at offset r = (x_i − x)/a with
// volume V_i, given b and ∂b cached at x. Returns N_i; writes ∇N_i.
template <int Dim>
inline double shape_pair(const BasisVec<Dim>& b, const BasisJac<Dim>& db, const Vec<Dim>& r,
                         double V, double inv_a, Vec<Dim>& grad_N) {
  Vec<Dim> grad_phi;
  const double phi = kernel_value_gradient<Dim>(r, grad_phi);
  const double bh = b[0] + b.template tail<Dim>().dot(r);
  // ∇N = [(∂b)ᵀh − b_{1..d}/a] Φ V − (b·h) ∇_rΦ V / a
  grad_N = ((db.row(0).transpose() + db.template bottomRows<Dim>().transpose() * r) -
            inv_a * b.template tail<Dim>()) * (phi * V) -
           (bh * V * inv_a) * grad_phi;
  return bh * phi * V;
}

// N_i(x) alone.
template <int Dim>
inline double shape_value(const BasisVec<Dim>& b, const Vec<Dim>& r, double V) {
  return (b[0] + b.template tail<Dim>().dot(r)) * kernel_value<Dim>(r) * V;
}

// b and ∂b at every query point q from its neighbor row (indices into x, V).
template <int Dim>
void compute_correction(const CorrectionParams& p, const PeriodicBox<Dim>& box,
                        const Vec<Dim>* queries, Index query_count, const Vec<Dim>* x,
                        const double* V, const NeighborList& neighbors, CorrectionCache<Dim>& out);

}  // namespace mlsrk
