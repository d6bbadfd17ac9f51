#include "mlsrk/time_stepping/total_lagrangian.hpp"

#include "mlsrk/approximation/fused_correction.hpp"
#include "mlsrk/core/parallel.hpp"

#include <cmath>

namespace mlsrk {

template <int Dim>
bool TotalLagrangian<Dim>::update(const ParticleData<Dim>& p, const CorrectionParams& cp,
                                  const PeriodicBox<Dim>& box) {
  const Index n = p.size();
  std::vector<Index> rows;
  for (Index i = 0; i < n; ++i)
    if (p.lagrangian[i]) rows.push_back(i);
  std::vector<Index> ids(rows.size());
  for (size_t k = 0; k < rows.size(); ++k) ids[k] = p.id[rows[k]];
  if (rows == rows_ && ids == built_ids_) return active();
  rows_ = std::move(rows);
  built_ids_ = std::move(ids);
  const Index m = size();
  if (m == 0) return false;
  std::vector<Vec<Dim>> X(static_cast<size_t>(m));
  std::vector<double> V0(static_cast<size_t>(m));
  for (Index k = 0; k < m; ++k) {
    X[k] = p.X[rows_[k]];
    V0[k] = p.V0[rows_[k]];
  }
  const double support = kKernelSupport * cp.a;
  grid_.build(X.data(), m, 0.5 * support, box);
  build_neighbor_list(grid_, X.data(), m, support, list_);
  // Neighbours of the same material only: two bodies of different materials do not share
  // a reference configuration (they meet through the current-configuration coupling).
  NeighborList same;
  same.offsets.assign(static_cast<size_t>(m) + 1, 0);
  for (Index k = 0; k < m; ++k) {
    const auto mat = p.material[rows_[k]];
    for (Index s = list_.offsets[k]; s < list_.offsets[k + 1]; ++s)
      if (p.material[rows_[list_.indices[s]]] == mat) same.indices.push_back(list_.indices[s]);
    same.offsets[k + 1] = static_cast<Index>(same.indices.size());
  }
  list_.offsets.swap(same.offsets);
  list_.indices.swap(same.indices);
  sort_neighbor_rows(list_);
  // The linear-gradient correction makes Σ_j (X_j − X_i) ⊗ ∇_X N_j(X_i) = I: F = I at
  // rest and F exact for every affine motion.
  correct_and_tabulate<Dim>(cp, box, X.data(), V0.data(), m, list_, true, cache_, table_);
  return true;
}

template <int Dim>
void TotalLagrangian<Dim>::deformation_gradients(ParticleData<Dim>& p, const PeriodicBox<Dim>& box) const {
  const Index m = size();
#pragma omp parallel for schedule(static) if (parallel_rows(m))
  for (Index k = 0; k < m; ++k) {
    const Index i = rows_[k];
    Mat<Dim> F = Mat<Dim>::Zero();
    for (Index s = list_.offsets[k]; s < list_.offsets[k + 1]; ++s)
      F.noalias() += box.displacement(p.x[i], p.x[rows_[list_.indices[s]]]) * table_.G[s].transpose();
    p.F[i] = F;
  }
}

template <int Dim>
void TotalLagrangian<Dim>::add_forces(const ParticleData<Dim>& p, const PeriodicBox<Dim>& box, double a,
                                      double alpha, const std::vector<double>& E,
                                      std::vector<Vec<Dim>>& force) const {
  const Index m = size();
  // First Piola stress V0 P = V0 J σ F⁻ᵀ per row, then the gather through the mirrored
  // entries, as the current-configuration force of solver.cpp.
  std::vector<Mat<Dim>> VP(static_cast<size_t>(m));
#pragma omp parallel for schedule(static) if (parallel_items(m))
  for (Index k = 0; k < m; ++k) {
    const Index i = rows_[k];
    const Mat<Dim>& F = p.F[i];
    VP[k] = (p.V0[i] * F.determinant()) * p.sigma[i] * F.inverse().transpose();
  }
  const double inv_a = 1.0 / a, inv_ad = std::pow(inv_a, Dim);
#pragma omp parallel for schedule(static) if (parallel_rows(m))
  for (Index k = 0; k < m; ++k) {
    const Index i = rows_[k];
    Vec<Dim> f = Vec<Dim>::Zero();
    for (Index s = list_.offsets[k]; s < list_.offsets[k + 1]; ++s)
      f.noalias() -= VP[list_.indices[s]] * table_.G[table_.mirror[s]];
    if (alpha > 0.0) {
      // Hourglass control (header; Ganzenmüller 2015, eq. 21).
      const double scale = 0.5 * alpha * E[p.material[i]] * p.V0[i] * inv_ad;
      for (Index s = list_.offsets[k]; s < list_.offsets[k + 1]; ++s) {
        const Index j = rows_[list_.indices[s]];
        if (j == i) continue;
        const Vec<Dim> X = box.displacement(p.X[i], p.X[j]);
        const Vec<Dim> x = box.displacement(p.x[i], p.x[j]);
        const double r = x.norm(), R2 = X.squaredNorm();
        if (!(r > 0.0)) continue;
        const double w = kernel_value<Dim>(Vec<Dim>(X * inv_a));
        const double delta = ((p.F[i] + p.F[j]) * X - 2.0 * x).dot(x) / r;
        f -= (scale * p.V0[j] * w / R2 * delta / r) * x;
      }
    }
    force[i] += f;
  }
}

template <int Dim>
void TotalLagrangian<Dim>::velocity_gradients(ParticleData<Dim>& p, std::vector<Vec<Dim>>& uh,
                                              std::vector<Vec<Dim>>& pull) const {
  const Index m = size();
#pragma omp parallel for schedule(static) if (parallel_rows(m))
  for (Index k = 0; k < m; ++k) {
    const Index i = rows_[k];
    Mat<Dim> Fdot = Mat<Dim>::Zero();
    Vec<Dim> u = Vec<Dim>::Zero(), held = Vec<Dim>::Zero();
    for (Index s = list_.offsets[k]; s < list_.offsets[k + 1]; ++s) {
      const Index j = rows_[list_.indices[s]];
      const Vec<Dim>& uj = p.u[j];
      Fdot.noalias() += uj * table_.G[s].transpose();
      u.noalias() += table_.N[s] * uj;
      if (p.kinematic[j]) held.noalias() += table_.N[s] * (uj - p.u[i]);
    }
    p.L[i] = Fdot * p.F[i].inverse();
    uh[i] = u;
    pull[i] = held;
  }
}

template class TotalLagrangian<2>;
template class TotalLagrangian<3>;

}  // namespace mlsrk
