#pragma once
// Cahn–Hilliard phase evolution on the particles (docs/design.md §10, pass 7 of §9):
//   ∂c_k/∂t = ∇·(L ∇μ_k),   μ_k = f'(c_k) − κ ∇²c_k − β,   β = (1/K) Σ_l (f'(c_l) − κ ∇²c_l)
// for K = 2..4 phases. β is the Lagrange multiplier of Σ_k c_k = 1 (Kim 2012, "Phase-field
// models for multi-component fluid flows", CiCP 12): with one mobility for all phases
// Σ_k μ_k = 0, so Σ_k ∂c_k/∂t = 0 and Σ c = 1 is kept to round-off. For K = 2 it is the
// binary equation for c_0 (c_1 = 1 − c_0, β = 0 for the symmetric double well).
//
// Galerkin weak form with nodal integration, test and trial functions N_i (see the .cpp):
//   w_i μ_ik = w_i f'(c_ik) + κ Σ_j V_j ∇N_i(x_j)·∇c_k(x_j)
//   w_i ∂c_ik/∂t = − Σ_j V_j L_j ∇N_i(x_j)·∇μ_k(x_j),    ∇q(x_j) = Σ_l q_l ∇N_l(x_j)
// (both operators with a consistent O(a²) penalty on the zigzag mode: apply_operator)
// with the weight w_i = V0_i (the rest volume; see weights() for why not the row sum
// Σ_j N_i(x_j) V_j). Decision:
// The talk's spec writes the f' term as Σ_j N_i(x_j) f'(c_j) V_j; we lump it to w_i f'(c_i),
// which makes μ_i exactly ∂E_h/∂c_i / w_i of the discrete free energy
//   E_h = Σ_i w_i Σ_k f(c_ik) + (κ/2) Σ_j V_j Σ_k |∇c_k(x_j)|²  (+ a zigzag penalty, .cpp),
// so that dE_h/dt = −Σ_j V_j L_j Σ_k |∇μ_k(x_j)|² ≤ 0 holds exactly in semi-discrete
// form, and Σ_i w_i c_i is conserved because Σ_i ∇N_i(x_j) = 0.
//
// Walls: mirror ghosts carry their source's c and μ, so a source's basis function is
// N_s + Σ_{ghosts g of s} N_g; quadrature runs over the real particles only (the weak
// form's integral over the domain). That keeps both identities above exact and gives the
// natural no-flux condition at walls.
#include <vector>

#include "mlsrk/approximation/correction.hpp"
#include "mlsrk/approximation/neighbor_grid.hpp"
#include "mlsrk/core/periodic_box.hpp"
#include "mlsrk/core/types.hpp"
#include "mlsrk/materials/mixture.hpp"

namespace mlsrk {

enum class FreeEnergy : int {
  DoubleWell = 0,  // f(c) = A c²(1 − c)²: immiscible, interfaces c = ½[1 + tanh(x/√(2κ/A))]
  Quadratic = 1,   // f(c) = (A/2) c²: miscible, mixes toward uniform c (diffusion L A)
};
enum class Mobility : int {
  Constant = 0,    // L = L0
  Degenerate = 1,  // L = L0 max((1 − Σ_k c_k²)/2, floor) (= L0 c(1 − c) for K = 2)
};
enum class PhaseIntegrator : int {
  // Plain explicit update: forward Euler, split into as many substeps of at most the
  // phase-field limit as the mechanical step needs (one when it is already below it).
  Euler = 0,
  // Runge–Kutta–Legendre super-step, second order (RKL2, Meyer, Balsara & Aslam 2014,
  // JCP 257): s stages cover Δt ≤ Δt_Euler (s² + s − 2)/4, so the cost grows like √Δt.
  Rkl2 = 1,
};

struct PhaseFieldParams {
  bool enabled = false;
  int phases = 2;                    // K
  double kappa = 1e-6;               // κ (J/m = Pa·m²)
  double barrier = 1.0;              // A (Pa)
  double mobility = 1e-3;            // L0 (m²/(Pa·s))
  double mobility_floor = 0.0;       // Degenerate only: lower bound of (1 − Σc²)/2
  FreeEnergy free_energy = FreeEnergy::DoubleWell;
  Mobility mobility_model = Mobility::Degenerate;
  PhaseIntegrator integrator = PhaseIntegrator::Rkl2;
  // σ of the zigzag-mode penalty (σκ/2a²) Σ_i w_i (c_i − c^h(x_i))² added to E_h (see
  // apply_operator in the .cpp); 0 is the plain nodal-integration energy.
  double stabilization = 1.0;
  double safety = 0.45;              // fraction of the forward-Euler limit 2/λ_max used
};

// Free-energy density and derivatives per phase (A = barrier).
inline double free_energy_f(const PhaseFieldParams& p, double c) {
  if (p.free_energy == FreeEnergy::Quadratic) return 0.5 * p.barrier * c * c;
  return p.barrier * c * c * (1.0 - c) * (1.0 - c);
}
inline double free_energy_df(const PhaseFieldParams& p, double c) {
  if (p.free_energy == FreeEnergy::Quadratic) return p.barrier * c;
  return 2.0 * p.barrier * c * (1.0 - c) * (1.0 - 2.0 * c);
}
// Largest f'' on [0, 1]: 2A for the double well, A for the quadratic.
inline double free_energy_d2f_max(const PhaseFieldParams& p) {
  return p.free_energy == FreeEnergy::Quadratic ? p.barrier : 2.0 * p.barrier;
}
inline double mobility_of(const PhaseFieldParams& p, const Concentration& c) {
  if (p.mobility_model == Mobility::Constant) return p.mobility;
  double sq = 0.0;
  for (int k = 0; k < p.phases; ++k) sq += c[k] * c[k];
  return p.mobility * std::max(0.5 * (1.0 - sq), p.mobility_floor);
}
inline double mobility_max(const PhaseFieldParams& p) {
  if (p.mobility_model == Mobility::Constant) return p.mobility;
  // max of (1 − Σc²)/2 on the simplex is (1 − 1/K)/2, at c = 1/K.
  return p.mobility * std::max(0.5 * (1.0 - 1.0 / p.phases), p.mobility_floor);
}

// What the phase field reads of the solver's current neighborhood: work arrays cover the
// n particles and then the wall ghosts (ghost g is a mirror of ghost_source[g]); rows
// [0, rows) have neighbor lists and corrections (particles and near ghosts).
template <int Dim>
struct PhaseFieldContext {
  const PeriodicBox<Dim>* domain = nullptr;
  double inv_a = 1.0;
  Index n = 0, rows = 0, total = 0;
  const Vec<Dim>* x = nullptr;        // work positions [0, total)
  const double* V = nullptr;          // work volumes [0, total)
  const double* V0 = nullptr;         // rest volumes [0, n)
  const Index* ghost_source = nullptr;
  const NeighborList* neighbors = nullptr;
  const CorrectionCache<Dim>* cache = nullptr;
};

// Per-phase gradients at a point: column k is ∇c_k.
template <int Dim> using PhaseGrad = Eigen::Matrix<double, Dim, kMaxPhases>;
// (N, ∇N) of one neighbor pair.
template <int Dim> using PairValue = Eigen::Matrix<double, Dim + 1, 1>;
// Largest memory for the per-step pair table (beyond it pairs are recomputed per gather).
constexpr double kPairCacheBytes = 1.0e9;

template <int Dim>
class PhaseField {
 public:
  // Tabulates the shape functions of every pair of ctx for the following calls; the
  // solver calls it whenever the neighborhoods changed (each step). Every other call
  // reads the table when there is one.
  void prepare(const PhaseFieldContext<Dim>& ctx);
  // Advances c (one entry per particle) over dt with the configured integrator; returns
  // the number of evaluations of the right-hand side (the cost).
  int advance(const PhaseFieldParams& p, const PhaseFieldContext<Dim>& ctx,
              std::vector<Concentration>& c, double dt);
  // Forward-Euler limit 2·safety/λ_max of the linearized operator on this particle set:
  // λ_max ≤ L_max (κ λ_P² + f''_max λ_P), λ_P the largest eigenvalue of the discrete −∇²,
  // estimated by refresh_spectrum (power iteration; the solver calls it every
  // reorder_interval steps, advance() once if it never ran).
  void refresh_spectrum(const PhaseFieldParams& p, const PhaseFieldContext<Dim>& ctx);
  double euler_dt(const PhaseFieldParams& p) const;
  double laplacian_radius() const { return lambda_p_; }
  void set_laplacian_radius(double v) { lambda_p_ = v; }  // checkpoints
  int last_evaluations() const { return last_evaluations_; }
  // Discrete free energy E_h (J per unit depth in 2D) and Σ_i V0_i c_i per phase.
  double energy(const PhaseFieldParams& p, const PhaseFieldContext<Dim>& ctx,
                const std::vector<Concentration>& c);
  Concentration total(const PhaseFieldParams& p, const PhaseFieldContext<Dim>& ctx, const std::vector<Concentration>& c);
  // Σ_i w_i |c_clipped − c| accumulated over all clips (concentration moved by the bound
  // enforcement, in m^d), and the number of clipped particle updates.
  double clipped_amount() const { return clipped_; }
  Index clipped_count() const { return clipped_count_; }

 private:
  void weights(const PhaseFieldParams& p, const PhaseFieldContext<Dim>& ctx);
  // dc/dt at every particle into rate.
  void rate(const PhaseFieldParams& p, const PhaseFieldContext<Dim>& ctx,
            const std::vector<Concentration>& c, std::vector<Concentration>& out);
  // grad[j] = Σ_l q_l ∇N_l(x_j) for the particles j, q extended to ghosts by their source.
  void gradient(const PhaseFieldContext<Dim>& ctx, const std::vector<Concentration>& q, int K);
  // Weak-form −∇·(s ∇q) plus the zigzag penalty, ghost rows folded (see the .cpp).
  void apply_operator(const PhaseFieldParams& p, const PhaseFieldContext<Dim>& ctx,
                      const std::vector<Concentration>& q, int K, const double* scale,
                      std::vector<Concentration>& out);
  void clip(std::vector<Concentration>& c, int K);

  std::vector<double> w_, mobility_;
  std::vector<Concentration> qw_, interp_, resid_, mu_, rate0_, rate1_, y0_, y1_, y2_, rows_out_;
  std::vector<PhaseGrad<Dim>> grad_, flux_;
  std::vector<PairValue<Dim>> fwd_, bwd_;
  bool cached_ = false;
  double lambda_p_ = 0.0;
  int last_evaluations_ = 0;
  double clipped_ = 0.0;
  Index clipped_count_ = 0;
};

}  // namespace mlsrk
