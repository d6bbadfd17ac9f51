#pragma once
// What every material law of this folder provides (docs/adding_a_material.md), and the
// defaults of the elastic ones. A law is a struct of static members:
//   kind                      its MaterialKind;
//   plastic, flows, fluid     elastoplastic (F = F_e F_p, a return map, J_p = det F_p);
//                             flows (no rest shape: fluids and the plastic laws); fluid
//                             (the stress is a pressure of J alone: the passes keep its F
//                             volumetric and give it the number-density pressure, shifting
//                             and the walls' viscous images, docs/design.md §5);
//   stiffness(p)              ρc² of longitudinal waves at rest (the CFL limit);
//   stress<Dim>(p, F, Jp, J_rest)  the elastic Cauchy stress for F_e = F, with J_rest the
//                             volume ratio of the rest of the deformation (J_p J_r);
//   energy<Dim>(p, F, Jp)     the elastic energy per unit rest volume ψ(F_e);
//   tangent(p, J, Jp)         Lamé moduli of the stress increment (the implicit operator);
//   return_map<Dim>(p, dt, Fe, Jp), yield_function<Dim>(p, Fe)   (plastic laws);
//   pressure(p, J), J_at_pressure(p, pressure)   (fluid laws: the equation of state and
//                             its inverse, for the implicit active set and the hydrostatic
//                             start).
// An elastic law derives from ElasticLaw for the return map and yield function.
#include <limits>

#include "mlsrk/core/types.hpp"
#include "mlsrk/materials/material_params.hpp"

namespace mlsrk {

// Tangent Lamé moduli: dσ ≈ λ tr(dε) I + 2μ dε.
struct Lame {
  double lambda = 0.0, mu = 0.0;
};

struct ElasticLaw {
  static constexpr bool plastic = false;
  template <int Dim>
  static void return_map(const MaterialParams&, double, Mat<Dim>&, double&) {}
  // No yield surface: every state is inside.
  template <int Dim>
  static double yield_function(const MaterialParams&, const Mat<Dim>&) {
    return -std::numeric_limits<double>::infinity();
  }
};

}  // namespace mlsrk
