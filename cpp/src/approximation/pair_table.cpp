#include "mlsrk/approximation/pair_table.hpp"
#include "mlsrk/core/parallel.hpp"

#include <algorithm>

#include <Eigen/SVD>

namespace mlsrk {

void sort_neighbor_rows(NeighborList& list) {
  const Index rows = list.rows();
  // Insertion sort: the rows come out of the grid nearly sorted (storage is kept in cell
  // order), where it is linear; std::sort cost 3x more on them.
#pragma omp parallel for schedule(static) if (parallel_rows(rows))
  for (Index q = 0; q < rows; ++q) {
    std::int32_t* row = list.indices.data() + list.offsets[q];
    const Index len = list.offsets[q + 1] - list.offsets[q];
    for (Index i = 1; i < len; ++i) {
      const std::int32_t v = row[i];
      Index k = i;
      for (; k > 0 && row[k - 1] > v; --k) row[k] = row[k - 1];
      row[k] = v;
    }
  }
}

template <int Dim>
Mat<Dim> linear_gradient_transform(const Mat<Dim>& A) {
  if ((A - Mat<Dim>::Identity()).norm() < 0.2) return A.inverse().transpose();
  const Eigen::JacobiSVD<Mat<Dim>> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Vec<Dim> inv = Vec<Dim>::Zero();
  for (int k = 0; k < Dim; ++k)
    if (svd.singularValues()[k] > 0.8) inv[k] = 1.0 / svd.singularValues()[k];
  // (A⁺)ᵀ = U S⁺ Vᵀ
  return svd.matrixU() * inv.asDiagonal() * svd.matrixV().transpose();
}

template <int Dim>
void build_pair_table(const PeriodicBox<Dim>& box, double a, const Vec<Dim>* x, const double* V,
                      Index rows, const NeighborList& list, const CorrectionCache<Dim>& cache,
                      bool linear_gradient_correction, PairTable<Dim>& table) {
  const Index nnz = list.offsets[rows];
  table.N.resize(static_cast<size_t>(nnz));
  table.G.resize(static_cast<size_t>(nnz));
  table.mirror.resize(static_cast<size_t>(nnz));
  const double inv_a = 1.0 / a;
#pragma omp parallel for schedule(static) if (parallel_rows(rows))
  for (Index q = 0; q < rows; ++q) {
    const Index begin = list.offsets[q], end = list.offsets[q + 1];
    Mat<Dim> A = Mat<Dim>::Zero();
    for (Index s = begin; s < end; ++s) {
      const Index j = list.indices[s];
      const Vec<Dim> d = box.displacement(x[q], x[j]);  // x_j − x_q
      Vec<Dim> grad;
      table.N[s] = shape_pair<Dim>(cache.b[q], cache.db[q], Vec<Dim>(d * inv_a), V[j], inv_a, grad);
      table.G[s] = grad;
      A.noalias() += d * grad.transpose();
      table.mirror[s] = mirror_entry(list, rows, q, j);
    }
    // G ← A⁻ᵀ G makes Σ_j (x_j − x_q) ⊗ G_j = A A⁻¹ = I. A is I + O(ε) wherever the
    // neighborhood is healthy (‖A − I‖ < 0.2: the plain inverse). Elsewhere (thin or
    // stretched neighborhoods where the guard acts, pairs, lines) the gradient is not
    // amplified: the pseudo-inverse of A keeps only singular values above 0.8, so that
    // Σ (x_j − x_q) ⊗ G_j is the orthogonal projector P onto the well-spanned directions,
    // symmetric, hence still torque-free for an isotropic stress. (Uncorrected, a spinning
    // water drop shedding pairs drifted its angular momentum by 2e-8 per step; with the
    // plain inverse wherever det A > 0.1, a block whose rest volume doubles blew up at
    // step 15, its stretched neighborhoods' gradients amplified up to 10×.) A lone point
    // (A = 0) keeps G = 0.
    if (!linear_gradient_correction) continue;
    const Mat<Dim> T = linear_gradient_transform<Dim>(A);
    for (Index s = begin; s < end; ++s) table.G[s] = T * table.G[s];
  }
}

template Mat<2> linear_gradient_transform<2>(const Mat<2>&);
template Mat<3> linear_gradient_transform<3>(const Mat<3>&);
template void build_pair_table<2>(const PeriodicBox<2>&, double, const Vec<2>*, const double*, Index,
                                  const NeighborList&, const CorrectionCache<2>&, bool, PairTable<2>&);
template void build_pair_table<3>(const PeriodicBox<3>&, double, const Vec<3>*, const double*, Index,
                                  const NeighborList&, const CorrectionCache<3>&, bool, PairTable<3>&);

}  // namespace mlsrk
