// The material laws of laws/ against the interface of laws/elastic_law.hpp, each checked the
// same way, and a toy law added the way docs/adding_a_material.md says for a new
// constitutive law (a struct with the interface's members, and its entry in a LawList):
//  - the stress is the energy's derivative, σ = (∂ψ/∂F) Fᵀ / J (central differences);
//  - the tangent moduli are the stress's slope at rest: σ(I + ε) = λ tr ε I + 2μ ε + O(ε²);
//  - the CFL stiffness is at least the tangent's λ + 2μ at rest;
//  - a return map lands inside the yield surface and a second one changes nothing; an
//    elastic law's leaves F_e alone;
//  - a fluid law's stress is its pressure p(J) alone, and J_at_pressure inverts it;
//  - visit_law / LawList::visit hand each kind its law, and the library's dispatching
//    functions (cauchy_stress, energy_density, fluid_pressure) give each built-in law's own
//    results (the toy is not in the library's list, so it is checked through its own).
#include <random>

#include "check.hpp"
#include "mlsrk/materials/material.hpp"
#include "mlsrk/materials/return_mapping.hpp"

using namespace mlsrk;

namespace {

// The toy: St. Venant–Kirchhoff, ψ = μ E:E + λ/2 tr²E with E = (FᵀF − I)/2, second
// Piola–Kirchhoff S = 2μE + λ tr(E) I, σ = F S Fᵀ / J (Bonet & Wood 2008, §6.4.2). It
// reads μ and λ, which MaterialParams has; a law with new parameters would add members
// there (and to for_each_material_param).
constexpr auto kToyKind = static_cast<MaterialKind>(100);
struct SaintVenantKirchhoff : ElasticLaw {
  static constexpr MaterialKind kind = kToyKind;
  static constexpr bool flows = false;
  static constexpr bool fluid = false;
  static double stiffness(const MaterialParams& p) { return p.lambda + 2.0 * p.mu; }
  template <int Dim>
  static Mat<Dim> stress(const MaterialParams& p, const Mat<Dim>& F, double /*Jp*/, double J_rest) {
    const Mat<Dim> I = Mat<Dim>::Identity();
    const Mat<Dim> E = 0.5 * (F.transpose() * F - I);
    const Mat<Dim> S = 2.0 * p.mu * E + p.lambda * E.trace() * I;
    return F * S * F.transpose() / (F.determinant() * J_rest);
  }
  template <int Dim>
  static double energy(const MaterialParams& p, const Mat<Dim>& F, double /*Jp*/) {
    const Mat<Dim> E = 0.5 * (F.transpose() * F - Mat<Dim>::Identity());
    return p.mu * E.squaredNorm() + 0.5 * p.lambda * E.trace() * E.trace();
  }
  static Lame tangent(const MaterialParams& p, double, double) { return {p.lambda, p.mu}; }
};

// Every built-in law and the toy.
using LawsUnderTest =
    LawList<TaitFluid, NeoHookeanSolid, SnowStomakhin2013, DruckerPragerKlar2016, VonMisesHencky, SaintVenantKirchhoff>;

MaterialParams params_for(MaterialKind kind) {
  MaterialParams p;
  p.kind = kind;
  p.density = 1000.0;
  p.bulk_modulus = 1e5;
  p.tension = true;  // the EOS's own derivative, without the free-surface cut at p = 0
  p.mu = 3e4;
  p.lambda = 5e4;
  p.friction_angle = 0.5236;
  p.yield_stress = 2e3;
  return p;
}

template <class Law, int Dim>
void check_law(const char* name) {
  test::ScopedContext ctx(std::string(name) + " " + std::to_string(Dim) + "D");
  const MaterialParams p = params_for(Law::kind);
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  auto random_F = [&](double size) {
    Mat<Dim> F;
    do {
      for (int a = 0; a < Dim; ++a)
        for (int b = 0; b < Dim; ++b) F(a, b) = (a == b) + size * g(rng);
    } while (F.determinant() < 0.7);
    return F;
  };
  const double scale = p.lambda + 2.0 * p.mu;
  for (double Jp : {1.0, 0.97}) {
    // σ = (∂ψ/∂F) Fᵀ / J.
    for (int trial = 0; trial < 4; ++trial) {
      const Mat<Dim> F = random_F(0.1);
      const double h = 1e-6;
      Mat<Dim> P;
      for (int a = 0; a < Dim; ++a)
        for (int b = 0; b < Dim; ++b) {
          Mat<Dim> Fp = F, Fm = F;
          Fp(a, b) += h;
          Fm(a, b) -= h;
          P(a, b) = (Law::template energy<Dim>(p, Fp, Jp) - Law::template energy<Dim>(p, Fm, Jp)) / (2.0 * h);
        }
      const Mat<Dim> from_energy = P * F.transpose() / F.determinant();
      const Mat<Dim> sigma = Law::template stress<Dim>(p, F, Jp, 1.0);
      CHECK_NEAR((from_energy - sigma).norm(), 0.0, 1e-7 * scale);
      // The dispatch gives the same stress and energy as the law itself.
      if (Law::kind != kToyKind) {
        CHECK(cauchy_stress<Dim>(p, F, Mat<Dim>::Zero(), Jp) == sigma);
        CHECK(energy_density<Dim>(p, F, Jp) == Law::template energy<Dim>(p, F, Jp));
      }
    }
    // The tangent at rest.
    Mat<Dim> eps = random_F(1.0) - Mat<Dim>::Identity();
    eps = 0.5 * (eps + eps.transpose()).eval();
    eps *= 1e-5 / eps.norm();
    const Lame t = Law::tangent(p, 1.0, Jp);
    const Mat<Dim> linear = t.lambda * eps.trace() * Mat<Dim>::Identity() + 2.0 * t.mu * eps;
    const Mat<Dim> sigma = Law::template stress<Dim>(p, Mat<Dim>::Identity() + eps, Jp, 1.0);
    CHECK_NEAR((sigma - linear).norm(), 0.0, 1e-4 * linear.norm());
    if (Jp == 1.0) CHECK(Law::stiffness(p) >= t.lambda + 2.0 * t.mu - 1e-9 * scale);
  }
  if constexpr (Law::fluid) {
    const Mat<Dim> F = random_F(0.1);
    const double J = F.determinant();
    const Mat<Dim> sigma = Law::template stress<Dim>(p, F, 1.0, 1.0);
    CHECK_NEAR((sigma + Law::pressure(p, J) * Mat<Dim>::Identity()).norm(), 0.0, 1e-12 * scale);
    for (double pressure : {0.0, 10.0, 1e3, 5e4})
      CHECK_NEAR(Law::pressure(p, Law::J_at_pressure(p, pressure)), pressure, 1e-9 * (pressure + 1.0));
    CHECK(fluid_pressure(p, J) == Law::pressure(p, J));
  } else if (Law::kind != kToyKind) {  // the toy's kind is unknown to the library's list
    bool refused = false;
    try {
      fluid_pressure(p, 1.0);
    } catch (const std::invalid_argument&) {
      refused = true;
    }
    CHECK(refused);
  }
  // Return map: inside, then idempotent; elastic laws leave F_e as it is.
  for (int trial = 0; trial < 4; ++trial) {
    Mat<Dim> F = random_F(0.15);
    const Mat<Dim> F0 = F;
    double Jp = 1.0;
    Law::template return_map<Dim>(p, 1e-4, F, Jp);
    if constexpr (!Law::plastic) {
      CHECK(F == F0 && Jp == 1.0);
      CHECK(std::isinf(Law::template yield_function<Dim>(p, F)));
    } else {
      CHECK(Law::template yield_function<Dim>(p, F) <= 1e-9 * scale);
      Mat<Dim> G = F;
      double Jq = Jp;
      Law::template return_map<Dim>(p, 1e-4, G, Jq);
      CHECK_NEAR((G - F).norm(), 0.0, 1e-12);
      CHECK_NEAR(Jq, Jp, 1e-12);
    }
  }
}

template <class Law>
void check_both(const char* name) {
  check_law<Law, 2>(name);
  check_law<Law, 3>(name);
  // The list hands this kind its law.
  CHECK(LawsUnderTest::visit(Law::kind, [](auto law) { return decltype(law)::kind; }) == Law::kind);
}

}  // namespace

int main() {
  check_both<TaitFluid>("Fluid");
  check_both<NeoHookeanSolid>("NeoHookean");
  check_both<SnowStomakhin2013>("Snow");
  check_both<DruckerPragerKlar2016>("Sand");
  check_both<VonMisesHencky>("VonMises");
  check_both<SaintVenantKirchhoff>("toy SaintVenantKirchhoff");
  // The library's list has every kind of the model table but not the toy.
  for (MaterialKind k : {MaterialKind::Fluid, MaterialKind::NeoHookean, MaterialKind::Snow, MaterialKind::Sand,
                         MaterialKind::VonMises})
    CHECK(visit_law(k, [](auto law) { return decltype(law)::kind; }) == k);
  bool refused = false;
  try {
    visit_law(kToyKind, [](auto) { return 0; });
  } catch (const std::invalid_argument&) {
    refused = true;
  }
  CHECK(refused);
  CHECK(is_plastic(MaterialKind::Sand) && !is_plastic(MaterialKind::NeoHookean));
  CHECK(params_for(MaterialKind::NeoHookean).flows() == false && params_for(MaterialKind::Fluid).flows());
  return mlsrk::test::report("test_material_laws");
}
