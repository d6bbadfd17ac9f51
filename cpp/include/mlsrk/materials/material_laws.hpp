#pragma once
// The material laws, listed once (docs/adding_a_material.md): every operation that depends
// on the law (stress, energy, sound speed, return map, yield function, tangent moduli) goes
// through visit_law, which hands the law of a MaterialKind to a generic callable. A new law
// is a struct in laws/ (the members of laws/elastic_law.hpp), its MaterialKind value and
// its entry in the list below; its row in material_models.hpp gives it a name, parameters
// and a Python class.
#include <stdexcept>
#include <string>
#include <utility>

#include "mlsrk/materials/laws/drucker_prager_klar2016.hpp"
#include "mlsrk/materials/laws/neo_hookean.hpp"
#include "mlsrk/materials/laws/snow_stomakhin2013.hpp"
#include "mlsrk/materials/laws/tait_fluid.hpp"
#include "mlsrk/materials/laws/von_mises.hpp"

namespace mlsrk {

template <class... Laws>
struct LawList {
  // f(Law{}) for the law whose kind is k.
  template <class F>
  static decltype(auto) visit(MaterialKind k, F&& f) {
    return visit_from<Laws...>(k, std::forward<F>(f));
  }

 private:
  template <class Law, class... Rest, class F>
  static decltype(auto) visit_from(MaterialKind k, F&& f) {
    if constexpr (sizeof...(Rest) == 0) {
      if (k != Law::kind) throw std::invalid_argument("unknown MaterialKind " + std::to_string(static_cast<int>(k)));
      return f(Law{});
    } else {
      if (k == Law::kind) return f(Law{});
      return visit_from<Rest...>(k, std::forward<F>(f));
    }
  }
};

using MaterialLaws = LawList<TaitFluid, NeoHookeanSolid, SnowStomakhin2013, DruckerPragerKlar2016, VonMisesHencky>;

template <class F>
decltype(auto) visit_law(MaterialKind k, F&& f) {
  return MaterialLaws::visit(k, std::forward<F>(f));
}

}  // namespace mlsrk
