#pragma once
// Return mappings of the elastoplastic materials (docs/design.md §8): given the trial elastic
// deformation F_e (after F ← (I + LΔt) F) and the plastic volume ratio J_p = det F_p,
// project F_e onto the elastic region and move the difference into F_p. Only J_p is
// stored (the models need no more of F_p): F_p = F_e^{-1} F is implied. Each law's map is
// in its file of laws/.
//
// Properties (checked in cpp/tests/materials/test_return_mapping.cpp and
// tests/materials/test_plasticity.py): the result lies on or inside the yield surface;
// projecting twice changes nothing; an elastic state is returned unchanged; the elastic
// energy at fixed hardening does not increase (for Snow this holds for moderate λ/μ, see
// the test); finite for degenerate and inverted F_e.
#include "mlsrk/materials/material.hpp"

namespace mlsrk {

// The law's return map; elastic laws leave F_e alone.
template <int Dim>
inline void return_mapping(const MaterialParams& p, double dt, Mat<Dim>& Fe, double& Jp) {
  visit_law(p.kind, [&](auto law) { decltype(law)::template return_map<Dim>(p, dt, Fe, Jp); });
}

// Distance outside the yield surface, in the units of the law's criterion (≤ 0 inside, 0
// on it; −∞ for the elastic laws), for tests: Snow max over k of the clamp violation of
// σ_k; Sand ‖dev τ‖ + α (tr τ − d p_c) (Pa, Kirchhoff); VonMises ‖dev τ‖ − √(2/3) σ_y (Pa).
template <int Dim>
inline double yield_function(const MaterialParams& p, const Mat<Dim>& Fe) {
  return visit_law(p.kind, [&](auto law) { return decltype(law)::template yield_function<Dim>(p, Fe); });
}

}  // namespace mlsrk
