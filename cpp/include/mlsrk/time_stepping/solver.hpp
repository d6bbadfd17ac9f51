#pragma once
// The explicit MLSRK time step (docs/design.md §9, the talk's Algorithm 1), one function per
// pass, called in order by step(). The phase field (passes 4–5, phase_field.hpp) runs
// between the boundary conditions and the F update, only when enabled; the return mapping
// (plasticity_pass) follows the F update and runs only in scenes with plastic or mixture
// materials.
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "mlsrk/approximation/correction.hpp"
#include "mlsrk/approximation/neighbor_grid.hpp"
#include "mlsrk/approximation/neighbor_skin.hpp"
#include "mlsrk/approximation/pair_table.hpp"
#include "mlsrk/boundaries/collider.hpp"
#include "mlsrk/boundaries/wall_ghosts.hpp"
#include "mlsrk/core/particles.hpp"
#include "mlsrk/materials/material.hpp"
#include "mlsrk/materials/mixture.hpp"
#include "mlsrk/materials/number_density.hpp"
#include "mlsrk/phase_field/phase_field.hpp"
#include "mlsrk/time_stepping/implicit_step.hpp"
#include "mlsrk/time_stepping/partition.hpp"
#include "mlsrk/time_stepping/solver_params.hpp"
#include "mlsrk/time_stepping/total_lagrangian.hpp"

namespace mlsrk {

// Thrown when a step produced non-finite positions or velocities.
struct DivergenceError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum Pass : int {
  kNeighbors = 0,
  kVolume,
  kCorrection,
  kStress,
  kMomentum,
  kImplicit,
  kBoundary,
  kPhaseField,
  kDeformation,
  kPlasticity,
  kFilter,
  kAdvection,
  kCheck,
  kPassCount
};
inline const char* pass_name(int p) {
  static const char* names[kPassCount] = {"neighbors", "volume", "correction", "stress",
                                          "momentum",  "implicit", "boundary", "phase_field", "deformation",
                                          "plasticity", "filter", "advection", "check"};
  return names[p];
}

template <int Dim>
class Solver {
 public:
  Solver(const SolverParams& params, const PeriodicBox<Dim>& domain, const Vec<Dim>& gravity);

  int add_material(const MaterialParams& m);
  // lagrangian: the total-Lagrangian formulation (total_lagrangian.hpp), for elastic
  // solids (NeoHookean) with explicit steps in a single-process run.
  void add_particles(const std::vector<Vec<Dim>>& x, const std::vector<double>& V,
                     const std::vector<Vec<Dim>>& u, int material, bool kinematic = false,
                     const std::vector<Concentration>& c = {}, bool lagrangian = false);
  int add_collider(const Collider<Dim>& c);
  void set_walls(bool enabled, Contact contact, double friction);
  // Cahn–Hilliard evolution of the concentrations of every particle (phase_field.hpp).
  void set_phase_field(const PhaseFieldParams& p);
  const PhaseFieldParams& phase_field_params() const { return phase_params_; }
  PhaseField<Dim>& phase_field() { return phase_; }
  // Rebuilds neighbors and corrections for the current positions and returns the discrete
  // free energy E_h / the totals Σ_i w_i c_i / the forward-Euler phase-field limit.
  double phase_field_energy();
  Concentration phase_field_total();
  double phase_field_dt();

  // Largest stable step for the current state (CFL, viscosity, gravity, user maximum).
  double stable_dt() const;
  // One step of size dt; dt ≤ 0 takes stable_dt().
  double step(double dt = 0.0);
  // One step of dt under the stable bound `bound` ≥ dt it was shortened from (a step
  // landing on a frame time, Solver::advance; a distributed run's driver).
  double step(double dt, double bound);
  // Steps until time `until`, the last step shortened to land on it. Returns steps taken.
  Index advance(double until);
  // Passes 1–3 without moving anything: internal force f_i = −Σ_j σ_j ∇N_i(x_j) V_j and
  // the lumped mass Σ_j N_i(x_j) m_j (a diagnostic: the momentum update divides by the
  // particle mass m_i), into force() and lumped_mass() (for conservation checks).
  void compute_forces();

  // The implicit step's F(u) (implicit_step.hpp (1)) for the current positions: the
  // change of the internal force over a step dt with velocities u (walls' images
  // following u linearly). For tests: it is the linearization of compute_forces().
  std::vector<Vec<Dim>> linearized_force(const std::vector<Vec<Dim>>& u, double dt);

  ParticleData<Dim>& particles() { return p_; }
  const ParticleData<Dim>& particles() const { return p_; }
  std::vector<Vec<Dim>>& force() { return force_; }
  std::vector<double>& lumped_mass() { return lumped_; }
  std::vector<double>& pressure() { return pressure_; }
  std::vector<Collider<Dim>>& colliders() { return colliders_; }
  const std::vector<MaterialParams>& materials() const { return materials_; }
  const SolverParams& params() const { return params_; }
  // The scene has a plastic material (return mapping runs) / a mixture (parameters from c,
  // F_r from the rest density). Either switches on the per-particle J_p, J_r paths.
  bool has_plastic() const { return plastic_; }
  bool has_mixture() const { return mixed_; }
  const NeighborList& neighbors() const { return neighbors_; }
  // Neighbor lists built from the grid / reused from the skin's candidates (neighbor_skin.hpp).
  Index neighbor_builds() const { return neighbor_builds_; }
  Index neighbor_reuses() const { return neighbor_reuses_; }
  Index ghost_count() const { return ghosts_.size(); }
  double time() const { return time_; }
  void set_time(double t) { time_ = t; }
  Index steps() const { return steps_; }
  // Restoring a checkpoint: the step count decides when storage is reordered.
  void set_steps(Index s) { steps_ = s; }
  double last_dt() const { return last_dt_; }
  // The bound the last step was taken under, before advance() shortened it to land on its
  // `until`: implicit steps grow from it (stable_dt). 0 = no step yet. Checkpointed.
  double step_bound() const { return step_bound_; }
  void set_step_bound(double b) { step_bound_ = b; }
  // One piece of a domain-decomposed run (partition.hpp): rows [0, owned) are its own, the
  // global sums go through the callbacks, and storage is never reordered (the driver keeps
  // the owned rows first). A default Partition is the single-process solver.
  void set_partition(Partition p) { partition_ = std::move(p); }
  const Partition& partition() const { return partition_; }
  // Sets the particle count to n (new rows zero-initialized): the driver of a distributed
  // run then writes every state field through the views.
  void resize_particles(Index n) {
    p_.resize(n);
    skin_.invalidate();
  }
  // Keeps the particles of storage rows `rows`, in that order (the driver's migration).
  void select_particles(const std::vector<Index>& rows) {
    for (Index r : rows)
      if (r < 0 || r >= p_.size()) throw std::out_of_range("select_particles: row out of range");
    p_.select(rows);
    skin_.invalidate();
  }
  // The runaway check of step(dt ≤ 0), for a step size chosen elsewhere (a global Δt).
  void check_time_step(double dt) const { check_dt(dt); }
  const std::array<double, kPassCount>& timings() const { return timings_; }
  // Iterations and residuals of the implicit solves (time_integration = "implicit").
  const ImplicitStats& implicit_stats() const { return implicit_stats_; }
  void reset_timings() { timings_.fill(0.0); }

 private:
  // 1. neighbors, volumes, correction b and ∂b
  void neighbor_pass();
  void volume_pass();
  void correction_pass();
  // 2. stress from F and L
  void stress_pass();
  // 3. acceleration from stress, velocity update, boundary conditions
  void force_gather();
  void momentum_pass(double dt);
  double update_mass(Index i) const;  // the mass that divides f_i in the momentum update
  void boundary_pass(double dt);
  // 3b. time_integration = "implicit": the stiff stress increment solved for (implicit_step.hpp)
  void implicit_pass(double dt);
  // The tangents of implicit_step.hpp per work row, their stiff parts scaled by θ.
  void stiff_coefficients(double dt, double theta);
  void conserve_implicit_momentum();  // the residual's net momentum removed per body
  // F(u) of implicit_step.hpp (1) for the velocities of every work row.
  void stiff_force(const std::vector<Vec<Dim>>& wvel, double dt, std::vector<Vec<Dim>>& out);
  // 6. velocity gradient, interpolated velocity, F update; F_r from c, return mapping
  void deformation_pass(double dt);
  void plasticity_pass(double dt);
  // 4–5. chemical potential and concentration update (phase field only)
  void phase_field_pass(double dt);
  PhaseFieldContext<Dim> phase_context() const;
  void prepare_neighborhoods();  // passes 1 (neighbors, volumes, correction) alone
  // 7. velocity filter, position update (and the optional blending)
  void filter_pass(double dt);
  // The grain contacts' dashpot on the filtered velocities (grain_contact.hpp); their
  // spring is in force_gather. grain_stiffness fills grain_k_ and grains_.
  void grain_pass(double dt);
  void grain_stiffness();
  bool loose_grain(Index i) const;  // no particle within GrainContact::loose of grain i
  void advection_pass(double dt);
  void shifting_velocities(double dt);  // u_s into shift_ (zero unless params_.shifting > 0)
  void check_pass();
  void check_dt(double dt) const;  // throws DivergenceError when Δt collapses
  double take_step(double dt, double bound);  // step(dt), recording the bound it was under
  // The wave bound cfl Δx / (c_max + |u|_max) of the current state (stable_dt's explicit
  // acoustic/elastic bound, |u|_max over every piece): the blending's share per step is
  // scaled by the step's bound over it (advection_pass).
  double wave_step() const;
  double max_speed() const;  // max |u| over the particles (every piece's, in a distributed run)
  // The correction to sticky image g's stress (of particle src): its viscous shear
  // continued linearly through the wall (stress_pass; docs/design.md §6).
  Mat<Dim> sticky_shear_extrapolation(Index g, Index src) const;
  // Throws DivergenceError naming the step and up to 10 particles for which bad(i) holds
  // ("<what> diverged at step …: k particle(s) with <state>, ids … . <advice>").
  template <class Bad>
  void stop_if_any(Bad bad, const char* what, const char* state, double dt, const char* advice) const;

  // Applies every contact condition (normal part) to velocity v of particle i (at x_i).
  // Sticky obstacles pin solids and granular particles to their velocity; a fluid's no-slip
  // is the sticky image's (wall_ghosts.hpp), so for fluids they only separate (docs/design.md §6).
  Vec<Dim> constrain(Index i, Vec<Dim> v) const;
  bool sticks(Index i) const;  // particle i is pinned by a sticky obstacle (constrain)
  bool pinnable(Index i) const;  // sticky obstacles pin particle i: not a fluid (constrain)
  double contact_reach(Index i) const;  // distance within which obstacles constrain particle i
  // An obstacle at distance d, normal n, constrains a particle of that reach (contact_reach).
  bool touches(double d, const Vec<Dim>& n, double touching, double reach) const;
  // Index of the nearest obstacle within `range` of x (colliders, then the domain's wall
  // faces, 2 per axis) and its normal; −1 if none.
  int nearest_obstacle(const Vec<Dim>& x, double range, Vec<Dim>& normal, double& distance) const;
  bool rubs(int obstacle) const;  // a collider's index or −1 (the walls): slip/separate with μ > 0
  void coulomb_friction(double dt);  // per contact patch, after the contact conditions
  Vec<Dim> surface_slip(Index i, const Vec<Dim>& obstacle_velocity) const;  // for coulomb_friction
  // The push of every near ghost on the particles this piece owns, per their material,
  // into ghost_push_ (only ghosts of obstacles with friction).
  void obstacle_push();
  // The number-density pair pressure force on particle i from the neighbor of its entry s.
  Vec<Dim> pair_pressure_force(Index i, Index s) const;

  SolverParams params_;
  PeriodicBox<Dim> domain_;
  DomainWalls<Dim> walls_;
  Vec<Dim> gravity_;
  CorrectionParams correction_params_;
  std::vector<MaterialParams> materials_;
  bool plastic_ = false, mixed_ = false;
  std::vector<Collider<Dim>> colliders_;
  ParticleData<Dim> p_;

  // Rows and work arrays cover the real particles [0, n) followed by the wall ghosts;
  // gathers read neighbors from the work arrays.
  WallGhosts<Dim> ghosts_;
  Index rows_ = 0;  // particles + near ghosts: the points with neighbor rows and a correction
  std::vector<Vec<Dim>> wx_, wu_;
  std::vector<double> wV_, wV0_, wm_;
  std::vector<Mat<Dim>> wsigma_;
  Mat<Dim> stress_F(Index i) const;  // the F whose stress a particle carries
  void fill_ghosts_volume();
  void fill_ghosts_velocity();
  Vec<Dim> ghost_velocity(Index g) const;  // ghost g's velocity from its source's
  void update_patch_spin();  // patch_spin_ for ghost_velocity
  std::vector<Mat<Dim>> patch_spin_;  // per obstacle × material: the contact patch's mean spin

  NeighborGrid<Dim> grid_;
  NeighborList neighbors_;
  SkinNeighbors<Dim> skin_;
  Index neighbor_builds_ = 0, neighbor_reuses_ = 0;
  CorrectionCache<Dim> cache_;
  PairTable<Dim> pairs_;
  TotalLagrangian<Dim> lagrangian_;  // reference-configuration table of the Lagrangian bodies
  double nd_C_ = 1.0, nd_kappa_ = 1.0;  // C and κ of number_density.hpp
  std::vector<double> nd_dwr_;        // per neighbor-list entry of a fluid row: W'(r)/r (number_density.hpp)
  std::vector<std::uint8_t> wfluid_;  // per row incl. ghosts: 1 for a fluid (the pair forces')
  std::vector<double> nd_share_;  // per particle: share of its pressure through pair forces
  std::vector<Vec<Dim>> force_, uh_, shift_;
  // boundary pass: nearest obstacle in range (−1: none), its normal, the contact
  // condition's impulse; per near ghost × material, the ghost's push (obstacle_push)
  std::vector<int> contact_id_;
  std::vector<double> contact_gap_;  // the distance to that obstacle
  std::vector<Vec<Dim>> contact_normal_, contact_impulse_, ghost_push_;
  std::vector<double> lumped_, pressure_, kernel_sum_, filter_c_, wpair_;  // wpair_: the pair pressure per work row
  std::vector<Vec<Dim>> filtered_, blend_, drift_, wall_blend_;
  std::vector<double> grain_k_;  // per material: the grain contact's pair stiffness (0: none)
  std::vector<int> grain_count_;  // per particle: its touching grain pairs (grain_pass)
  bool grains_ = false;           // some material has grain contacts
  std::vector<Vec<Dim>> wall_pull_;  // Σ over wall ghosts and kinematic g of N_g(x_i) (u_g − u_i)
  std::vector<Index> component_;  // connected component of each particle (conservative scheme)
  // implicit step (implicit_step.hpp): per work row the Galerkin tangent τ = V (a tr L I +
  // b (L + Lᵀ)) and the number-density β; per neighbor entry (W'/r)(x_i − x_j); work arrays
  std::vector<double> wstiff_a_, wstiff_b_, wnd_beta_, nd_sum_;
  std::vector<double> nd_spring_;  // per entry: the pair forces' radial stiffness (implicit_step.cpp)
  std::vector<Vec<Dim>> nd_pair_vec_, wvel_, implicit_rhs_, implicit_delta_, stiff_out_;
  std::vector<Mat<Dim>> wtau_;
  std::vector<double> wgnd_, implicit_inv_diag_;
  ImplicitStats implicit_stats_;
  PhaseFieldParams phase_params_;
  PhaseField<Dim> phase_;
  Partition partition_;

  double time_ = 0.0, last_dt_ = 0.0, step_bound_ = 0.0, wave_dt_ = 0.0;
  Index steps_ = 0;
  std::array<double, kPassCount> timings_{};
};

}  // namespace mlsrk
