#pragma once
// Sand: drucker_prager_klar2016 (Klár et al., "Drucker-Prager elastoplasticity for sand
// animation", SIGGRAPH 2016): StVK on the Hencky strain (hencky_stvk.hpp), a Drucker–Prager
// cone of friction angle φ and cohesion c, the volume correction of Tampubolon et al. 2017
// (via log J_p) and, optionally, the rate-dependent friction μ(I) of Jop, Forterre &
// Pouliquen 2006. Return mapping properties: cpp/tests/materials/test_return_mapping.cpp.
#include <algorithm>
#include <cmath>

#include "mlsrk/materials/laws/hencky_stvk.hpp"
#include "mlsrk/materials/svd.hpp"

namespace mlsrk {

// Drucker–Prager apex and friction coefficient. Yield: ‖dev τ‖ + α (tr τ − d p_c) ≤ 0
// with p_c = c cot φ. The return below is radial in the deviatoric plane (no dilatancy,
// plastic flow coaxial with dev τ), so in the simple shear of a flowing slope layer the
// shear plane is a plane of maximum shear stress: τ_n = ‖dev τ‖/√2 on it, normal stress
// −tr τ/d (the out-of-plane deviator is 0 in 3D). α is chosen so that this shear plane
// carries τ_n / σ_n = tan φ, i.e. a dry pile's repose angle and the sliding friction of a
// sheared layer are φ (Davis 1968: a non-dilatant Mohr–Coulomb material of angle φ_MC
// has τ_n/σ_n = sin φ_MC on its shear plane):
//   2D (plane strain, in-plane stress): α = tan φ / √2, Mohr–Coulomb with sin φ_MC = tan φ;
//   3D: α = √2 tan φ / 3.
// Measured in benchmarks/sand_repose.py (inclined-layer deceleration): with the Mohr–
// Coulomb cone α = sin φ/√2 a 2D layer slid with μ = 0.500 at φ = 30° (tan⁻¹ 0.5 = 26.6°,
// not 30°) and 0.621 at φ = 40° (sin 40° = 0.643), and heaps settled correspondingly low.
// Klár et al. 2016 (eq. 27) use α = √(2/3) 2 sin φ / (3 − sin φ), Mohr–Coulomb's
// compression meridian, which gives τ_n/σ_n = 2√3 sin φ/(3 − sin φ) in shear (tan⁻¹ of it
// is 34.7° at φ = 30°). Beyond φ = 45° (2D) or 40.9° (3D) the cone admits one tensile
// principal stress (Klár's 3D cone does beyond 36.9°).
template <int Dim>
inline double drucker_prager_alpha(double friction_angle) {
  const double t = std::tan(friction_angle);
  if constexpr (Dim == 2) return t / std::sqrt(2.0);
  return std::sqrt(2.0) * t / 3.0;
}

// drucker_prager_klar2016 in Hencky strain ε = log σ (principal), with StVK-Hencky
// τ = 2μ ε + λ tr(ε) I, and the volume correction of Tampubolon et al. 2017: v = log J_p
// (≥ 0) is the volume a particle gained at the apex (grains separated); compression first
// gives it back before the material resists elastically.
//   t_apex = d p_c / (dλ + 2μ), the strain trace of the apex;
//   tr ε + v ≥ t_apex: apex (or still loose): ε = (clamp(tr ε, 0, t_apex)/d) I, i.e. no
//       tension beyond cohesion, and no tension at all made out of stored gain;
//   else ε_c = ε + (s/d) I with s = min(v, max(−tr ε, 0)) (the gain cancels compression,
//       never creates tension), t = tr ε_c, δγ = ‖ε̂‖ + α (dλ + 2μ)/(2μ) (t − t_apex);
//       δγ > 0: ε = ε_c − δγ ε̂/‖ε̂‖ (onto the cone, volume kept: no dilatancy), else ε_c.
// J_p ← J_p det F_e^trial / det F_e^{n+1}; log J_p ≥ 0 stays true. Each branch moves
// |tr ε| and ‖ε̂‖ toward 0, so the StVK-Hencky energy never increases, and a projected
// state lands in the same branch again (idempotent).
// With μ(I) on (material_params.hpp) the cone constant depends on the plastic shear rate of the
// step: in simple shear γ̇ = √2 δγ/Δt (δγ the Hencky deviatoric increment, a tensor norm),
// p = −tr τ/d + p_c, I = γ̇ d √(ρ/p) = k δγ with k = √2 d √(ρ/p)/Δt, and
// α(I) = α_s + (α_2 − α_s) I/(I + I0). The return δγ = ‖ε̂‖ − α(k δγ) P (P = (dλ + 2μ)
// (t_apex − t)/(2μ), the pressure in shear-strain units) is a quadratic in δγ with one
// root in (0, ‖ε̂‖ − α_s P]: the state stays outside the static cone by the rate term,
// like Perzyna viscoplasticity, so a second projection in the same step moves it again.
// Off, the branch below is the rate-independent projection bit for bit.
template <int Dim>
inline double mu_i_increment(const MaterialParams& p, double dt, double excess, double P, double pressure) {
  const double a_s = drucker_prager_alpha<Dim>(p.friction_angle);
  const double gain = (drucker_prager_alpha<Dim>(p.friction_angle_dynamic) - a_s) * P;
  const double k = std::sqrt(2.0) * p.grain_diameter * std::sqrt(p.density / pressure) / dt;
  const double I0 = p.inertial_number_i0;
  // k x² + B x − excess I0 = 0, x > 0; the form without cancellation for either sign of B.
  const double B = I0 - k * excess + gain * k;
  const double root = std::sqrt(B * B + 4.0 * k * excess * I0);
  return B >= 0.0 ? 2.0 * excess * I0 / (B + root) : (root - B) / (2.0 * k);
}

inline bool mu_i_on(const MaterialParams& p) {
  return p.grain_diameter > 0.0 && p.friction_angle_dynamic > p.friction_angle;
}

template <int Dim>
inline void return_sand(const MaterialParams& p, double dt, Mat<Dim>& Fe, double& Jp) {
  const Svd<Dim> s = signed_svd(Fe);
  bool changed = false;  // a floored singular value changes F_e
  Vec<Dim> eps = hencky_strain(s, changed);
  const double log_trial = eps.sum();  // tr ε_trial = log det F_e^trial
  const double v = p.volume_correction ? std::log(Jp) : 0.0;
  const double stiff = Dim * p.lambda + 2.0 * p.mu;
  const double t_apex =
      p.cohesion > 0.0 && p.friction_angle > 0.0 ? Dim * p.cohesion / std::tan(p.friction_angle) / stiff : 0.0;
  if (log_trial + v >= t_apex) {
    eps.setConstant(std::clamp(log_trial, 0.0, t_apex) / Dim);
    changed = true;
  } else {
    const double shift = std::min(v, std::max(-log_trial, 0.0));
    if (shift > 0.0) {
      eps.array() += shift / Dim;
      changed = true;
    }
    const double t = eps.sum();
    const Vec<Dim> dev = eps.array() - t / Dim;
    const double norm = dev.norm();
    // μ = 0 (a fluid phase of a mixture): no shear strain is stored at all.
    double dgamma =
        p.mu > 0.0 ? norm + drucker_prager_alpha<Dim>(p.friction_angle) * stiff / (2.0 * p.mu) * (t - t_apex)
                   : norm;
    if (dgamma > 0.0 && p.mu > 0.0 && dt > 0.0 && mu_i_on(p)) {
      const double P = stiff / (2.0 * p.mu) * (t_apex - t);           // > 0 inside the cone's range
      const double pressure = stiff * (t_apex - t) / Dim;             // −tr τ/d + p_c (Pa)
      if (pressure > 0.0) dgamma = mu_i_increment<Dim>(p, dt, dgamma, P, pressure);
    }
    if (dgamma > 0.0 && norm > 0.0) {
      eps -= (dgamma / norm) * dev;
      changed = true;
    }
  }
  // An elastic state without stored volume gain is left bit for bit (no SVD round trip).
  if (!changed) return;
  Fe = svd_compose(s, Vec<Dim>(eps.array().exp()));
  Jp = std::exp(std::max(std::log(Jp) + log_trial - eps.sum(), 0.0));
}

struct DruckerPragerKlar2016 : HenckyStVK {
  static constexpr MaterialKind kind = MaterialKind::Sand;
  // Cohesionless grains: their pairs also touch (grain_contact.hpp, docs/design.md §7).
  static constexpr bool granular = true;
  template <int Dim>
  static void return_map(const MaterialParams& p, double dt, Mat<Dim>& Fe, double& Jp) {
    return_sand<Dim>(p, dt, Fe, Jp);
  }
  // ‖dev τ‖ + α (tr τ − d p_c) (Pa, Kirchhoff); beyond the apex (tension) the excess trace.
  template <int Dim>
  static double yield_function(const MaterialParams& p, const Mat<Dim>& Fe) {
    const auto [t, dev_norm] = invariants<Dim>(p, Fe);
    const double trace_tau = (Dim * p.lambda + 2.0 * p.mu) * t;
    const double apex = p.cohesion > 0.0 ? Dim * p.cohesion / std::tan(p.friction_angle) : 0.0;
    return std::max(dev_norm + drucker_prager_alpha<Dim>(p.friction_angle) * (trace_tau - apex),
                    trace_tau - apex);
  }
};

}  // namespace mlsrk
