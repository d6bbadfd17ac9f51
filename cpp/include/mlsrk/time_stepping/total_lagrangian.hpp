#pragma once
// The total-Lagrangian formulation of elastic solids (docs/design.md §12, issue 12 item 6):
// for the particles added with formulation="lagrangian", the shape functions and their
// gradients are evaluated once in the reference configuration X (neighbours fixed there),
// so a body stretched far beyond its kernel support keeps every neighbour it started with.
//
//   F_i = Σ_j (x_j − x_i) ⊗ ∇_X N_j(X_i)                   (the corrected MLSRK gradient of
//                                                            pair_table.hpp, so that an affine
//                                                            motion gives its F exactly)
//   f_i = −Σ_j V0_j P_j ∇_X N_i(X_j),   P = J σ F⁻ᵀ         (first Piola stress)
//   L_i = Ḟ_i F_i⁻¹,  Ḟ_i = Σ_j u_j ⊗ ∇_X N_j(X_i);  u^h_i = Σ_j N_j(X_i) u_j
//
// Σ_i f_i = 0 because Σ_i ∇_X N_i(X_j) = 0; Σ_i x_i × f_i = 0 because Σ_i x_i ⊗ ∇_X N_i(X_j)
// = F_j and F_j P_jᵀ = J σ_j is symmetric (Bonet & Lok 1999; the total-Lagrangian SPH of
// Bonet & Kulasegaram 2000 and Ganzenmüller 2015 has the same structure). The force is the
// exact gradient of Σ_j V0_j ψ(F_j): the scheme is variational, nothing is rate-integrated.
//
// Nodal integration leaves zero-energy (hourglass) modes: motions x_j − x_i ≠ F_i (X_j − X_i)
// that F does not see. The hourglass control of Ganzenmüller (2015, CMAME 286, eq. 21)
// penalizes them with central pair forces (both momenta kept; zero for affine motions):
//   f_i += −(α/2) Σ_j V0_i V0_j W(X_ij) E / |X_ij|² (δ_ij^i + δ_ij^j) x_ij / |x_ij|,
//   δ_ij^i + δ_ij^j = ((F_i + F_j) X_ij − 2 x_ij) · x_ij / |x_ij|,  X_ij = X_j − X_i,
// α the solver parameter `hourglass`, E the material's Young's modulus.
//
// Reference neighbours are Lagrangian particles of the same material within the kernel
// support at X; the table is rebuilt whenever the storage order of those particles changed
// (the first step, every reordering, a restored state), from X and V0 alone, so a restart
// builds the same table.
#include <vector>

#include "mlsrk/approximation/correction.hpp"
#include "mlsrk/approximation/neighbor_grid.hpp"
#include "mlsrk/approximation/pair_table.hpp"
#include "mlsrk/core/particles.hpp"
#include "mlsrk/core/periodic_box.hpp"

namespace mlsrk {

template <int Dim>
class TotalLagrangian {
 public:
  // Rebuilds the reference table if the Lagrangian rows (their ids in storage order)
  // changed since the last build. Returns true when the scene has Lagrangian particles.
  bool update(const ParticleData<Dim>& p, const CorrectionParams& cp, const PeriodicBox<Dim>& box);
  // F_i from the current positions, into p.F (every Lagrangian row, kinematic ones too).
  void deformation_gradients(ParticleData<Dim>& p, const PeriodicBox<Dim>& box) const;
  // force[i] += −Σ_j V0_j P_j ∇_X N_i(X_j) for every Lagrangian row, P from p.sigma and p.F,
  // plus the hourglass control of strength alpha (E: Young's modulus per material index).
  void add_forces(const ParticleData<Dim>& p, const PeriodicBox<Dim>& box, double a, double alpha,
                  const std::vector<double>& E, std::vector<Vec<Dim>>& force) const;
  // p.L[i] = Ḟ F⁻¹, uh[i] = Σ_j N_j(X_i) u_j and pull[i] = Σ_{j kinematic} N_j(X_i)(u_j − u_i)
  // (the clamps' share of u^h − u, which the blending adds without projection) for every
  // Lagrangian row.
  void velocity_gradients(ParticleData<Dim>& p, std::vector<Vec<Dim>>& uh,
                          std::vector<Vec<Dim>>& pull) const;

  bool active() const { return !rows_.empty(); }
  Index size() const { return static_cast<Index>(rows_.size()); }
  // Storage rows of the Lagrangian particles, in storage order.
  const std::vector<Index>& rows() const { return rows_; }
  // Reference neighbours of Lagrangian row k (compact index), for diagnostics.
  const NeighborList& neighbors() const { return list_; }

 private:
  std::vector<Index> rows_;       // storage row of compact index k
  std::vector<Index> built_ids_;  // p.id of rows_ at the last build
  NeighborGrid<Dim> grid_;
  NeighborList list_;  // compact indices, same material only, sorted
  CorrectionCache<Dim> cache_;
  PairTable<Dim> table_;  // N_j(X_i), ∇_X N_j(X_i), mirrors
};

}  // namespace mlsrk
