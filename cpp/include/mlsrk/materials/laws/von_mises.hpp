#pragma once
// VonMises: StVK on the Hencky strain (hencky_stvk.hpp) with a von Mises yield stress
// σ_y, optionally viscoplastic (Perzyna) with a plastic viscosity η: clay, dough (add a
// Newtonian viscosity for pastes). Textbook J2 plasticity (Simo & Hughes 1998, ch. 3).
#include <algorithm>
#include <cmath>

#include "mlsrk/materials/laws/hencky_stvk.hpp"
#include "mlsrk/materials/svd.hpp"

namespace mlsrk {

// von Mises on the Hencky strain: ‖dev τ‖ = 2μ ‖ε̂‖ ≤ √(2/3) σ_y. Rate-independent
// (η = 0): ε̂ is scaled back to the radius r = √(2/3) σ_y / (2μ). Viscoplastic (η > 0,
// Perzyna, backward Euler): the plastic increment is δγ = (‖ε̂‖ − r) / (1 + η/(2μ Δt)), so
// η → 0 recovers the projection and a large η lets the state sit outside the surface and
// relax toward it over about η/(2μ) seconds.
// Plastic flow is isochoric: J_p does not change.
template <int Dim>
inline void return_von_mises(const MaterialParams& p, double dt, Mat<Dim>& Fe, double& /*Jp*/) {
  const Svd<Dim> s = signed_svd(Fe);
  bool floored = false;
  Vec<Dim> eps = hencky_strain(s, floored);
  const double t = eps.sum();
  const Vec<Dim> dev = eps.array() - t / Dim;
  const double norm = dev.norm();
  // μ = 0 (a fluid phase of a mixture): no shear strain is stored at all.
  const double r = p.mu > 0.0 ? std::sqrt(2.0 / 3.0) * p.yield_stress / (2.0 * p.mu) : 0.0;
  const double excess = norm - r;
  if (excess <= 0.0 && !floored) return;
  if (excess > 0.0) {
    double dgamma = excess;
    if (p.plastic_viscosity > 0.0 && p.mu > 0.0)
      dgamma = excess / (1.0 + p.plastic_viscosity / (2.0 * p.mu * dt));
    eps -= (dgamma / norm) * dev;
  }
  Fe = svd_compose(s, Vec<Dim>(eps.array().exp()));
}

struct VonMisesHencky : HenckyStVK {
  static constexpr MaterialKind kind = MaterialKind::VonMises;
  template <int Dim>
  static void return_map(const MaterialParams& p, double dt, Mat<Dim>& Fe, double& Jp) {
    return_von_mises<Dim>(p, dt, Fe, Jp);
  }
  // ‖dev τ‖ − √(2/3) σ_y (Pa).
  template <int Dim>
  static double yield_function(const MaterialParams& p, const Mat<Dim>& Fe) {
    return invariants<Dim>(p, Fe).dev_tau_norm - std::sqrt(2.0 / 3.0) * p.yield_stress;
  }
};

}  // namespace mlsrk
