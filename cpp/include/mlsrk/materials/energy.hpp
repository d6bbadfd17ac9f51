#pragma once
// Stored elastic energy of the particles, Σ_i V0_i ψ(F_e,i) with each particle's
// parameters (mixed from its concentrations for a mixture, mixture.hpp) and the energy
// densities of material.hpp: a diagnostic for conservation checks (docs/design.md §4).
#include <vector>

#include "mlsrk/core/particles.hpp"
#include "mlsrk/materials/material.hpp"
#include "mlsrk/materials/mixture.hpp"

namespace mlsrk {

template <int Dim>
double elastic_energy(const ParticleData<Dim>& p, const std::vector<MaterialParams>& materials) {
  double total = 0.0;
  for (Index i = 0; i < p.size(); ++i) {
    const MaterialParams& mat = materials[p.material[i]];
    const double psi = mat.phases > 0 ? energy_density<Dim>(mix_params(mat, materials, p.c[i]), p.F[i], p.Jp[i])
                                      : energy_density<Dim>(mat, p.F[i], p.Jp[i]);
    total += p.V0[i] * psi;
  }
  return total;
}

}  // namespace mlsrk
