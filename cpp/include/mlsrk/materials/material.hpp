#pragma once
// Constitutive models of docs/design.md §8: the stress and energy of any material, by its
// law (material_laws.hpp; one file per law in laws/). Parameters are in SI units and were
// validated against the model table (material_models.hpp) before they reach here.
//   Fluid       laws/tait_fluid.hpp           Tait EOS, elastic in J (F = F_e)
//   NeoHookean  laws/neo_hookean.hpp          compressible Neo-Hookean (F = F_e)
//   Snow        laws/snow_stomakhin2013.hpp   fixed corotated, clamped σ, hardening
//   Sand        laws/drucker_prager_klar2016.hpp  Hencky StVK, Drucker–Prager cone, μ(I)
//   VonMises    laws/von_mises.hpp            Hencky StVK, von Mises (Perzyna) yield
// The elastoplastic laws split F = F_e F_p and project F_e by their return maps (laws/,
// dispatched by return_mapping.hpp).
#include <cmath>
#include <stdexcept>
#include <string>

#include "mlsrk/core/types.hpp"
#include "mlsrk/materials/material_laws.hpp"
#include "mlsrk/materials/material_params.hpp"

namespace mlsrk {

inline bool is_plastic(MaterialKind k) {
  return visit_law(k, [](auto law) { return decltype(law)::plastic; });
}
inline bool is_flowing(MaterialKind k) {
  return visit_law(k, [](auto law) { return decltype(law)::flows; });
}
inline bool is_fluid(MaterialKind k) {
  return visit_law(k, [](auto law) { return decltype(law)::fluid; });
}
// Grains: pairs of its particles also meet by contact (grain_contact.hpp).
inline bool is_granular(MaterialKind k) {
  return visit_law(k, [](auto law) { return decltype(law)::granular; });
}
inline bool MaterialParams::plastic() const { return is_plastic(kind); }
inline bool MaterialParams::flows() const { return is_flowing(kind); }
inline bool MaterialParams::fluid() const { return is_fluid(kind); }
inline bool MaterialParams::granular() const { return is_granular(kind); }
inline double MaterialParams::sound_speed() const {
  const double stiffness = visit_law(kind, [&](auto law) { return decltype(law)::stiffness(*this); });
  return std::sqrt(stiffness / density);
}

// f(Law{}) for a fluid law; a material of another law has no equation of state: `what`
// names the function in the error.
template <class F>
inline double with_fluid_law(const MaterialParams& p, const char* what, F&& f) {
  return visit_law(p.kind, [&](auto law) -> double {
    if constexpr (decltype(law)::fluid) return f(law);
    else throw std::invalid_argument(std::string(what) + ": the material is not a fluid");
  });
}

// A fluid law's equation of state p(J) and its inverse J(p) (p ≥ 0).
inline double fluid_pressure(const MaterialParams& p, double J) {
  return with_fluid_law(p, "fluid_pressure", [&](auto law) { return decltype(law)::pressure(p, J); });
}
inline double fluid_J_at_pressure(const MaterialParams& p, double pressure) {
  return with_fluid_law(p, "fluid_J_at_pressure",
                        [&](auto law) { return decltype(law)::J_at_pressure(p, pressure); });
}

// Elastic energy per unit rest volume of any material (F the elastic part F_e).
template <int Dim>
inline double energy_density(const MaterialParams& p, const Mat<Dim>& F, double Jp = 1.0) {
  return visit_law(p.kind, [&](auto law) { return decltype(law)::template energy<Dim>(p, F, Jp); });
}

// Tangent Lamé moduli of the elastic stress at volume ratio J (fluids) and J_p (hardening).
inline Lame tangent_moduli(const MaterialParams& p, double J, double Jp) {
  return visit_law(p.kind, [&](auto law) { return decltype(law)::tangent(p, J, Jp); });
}

// σ = σ_e(F_e) + σ_v(L). F is the elastic part F_e; J_rest = J_p J_r is the volume ratio of
// the rest of F = F_e F_p F_r, so that the Cauchy stress is τ / (J_e J_rest).
template <int Dim>
inline Mat<Dim> cauchy_stress(const MaterialParams& p, const Mat<Dim>& F, const Mat<Dim>& L,
                              double Jp = 1.0, double J_rest = 1.0) {
  Mat<Dim> sigma =
      visit_law(p.kind, [&](auto law) -> Mat<Dim> { return decltype(law)::template stress<Dim>(p, F, Jp, J_rest); });
  if (p.viscous()) {
    // σ_v = μ_v [L + Lᵀ − (2/d) tr(L) I] + ζ_v tr(L) I
    const Mat<Dim> I = Mat<Dim>::Identity();
    const double div = L.trace();
    sigma += p.viscosity * (L + L.transpose() - (2.0 / Dim) * div * I) + p.bulk_viscosity * div * I;
  }
  return sigma;
}

}  // namespace mlsrk
