// Material model table (material_models.hpp): every row's defaults lie in their ranges and
// convert to parameters of its kind; bad values are refused naming the parameter, the
// value and the range; the mixing rule is the table's. And a toy model added the way
// docs/adding_a_material.md says (one row; its kind's stress and energy exist already):
// "BulkShearSolid", a Neo-Hookean solid given by its bulk and shear moduli, works through
// the same checks, conversion, stress and energy as the built-in rows.
#include <string>

#include "check.hpp"
#include "mlsrk/materials/material_models.hpp"

using namespace mlsrk;

namespace {
// The toy: the one place a new model is declared (here a local row instead of a row of
// material_models(), so that the library's table stays as shipped).
MaterialModel toy_model() {
  using namespace models;
  return {"BulkShearSolid", "", MaterialKind::NeoHookean,
          "Neo-Hookean solid given by bulk modulus K and shear modulus G (3D: λ = K − 2G/3).",
          {density(1000.0),
           {"bulk_modulus", 1e5, 0.0, inf, true, false, "Pa", "bulk modulus K"},
           {"shear_modulus", 3e4, 0.0, inf, true, false, "Pa", "shear modulus G"},
           viscosity(), bulk_viscosity()},
          true,
          [](const std::vector<double>& v) {
            MaterialParams p;
            p.kind = MaterialKind::NeoHookean;
            p.density = v[0];
            p.mu = v[2];
            p.lambda = v[1] - 2.0 * v[2] / 3.0;
            p.viscosity = v[3];
            p.bulk_viscosity = v[4];
            return p;
          },
          [](const std::vector<double>& v) {
            if (!(v[1] > 2.0 * v[2] / 3.0))
              throw std::invalid_argument("bulk_modulus must be > 2/3 shear_modulus = " +
                                          format_number(2.0 * v[2] / 3.0) + ", got " + format_number(v[1]));
          }};
}

std::string error_of(const MaterialModel& m, const std::vector<double>& v) {
  try {
    check_material(m, v);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

std::vector<double> defaults(const MaterialModel& m) {
  std::vector<double> v;
  for (const auto& p : m.params) v.push_back(std::isinf(p.default_value) ? 0.5 * (p.lo + std::min(p.hi, 2.0 * p.lo + 2e3)) + 1.0 : p.default_value);
  return v;
}
}  // namespace

int main() {
  for (const MaterialModel& m : material_models()) {
    mlsrk::test::ScopedContext ctx(m.name);
    std::vector<double> v = defaults(m);
    if (std::string(m.name) == "NeoHookean") v = {1000.0, 1e5, 0.3, 0.0, 0.0};
    if (std::string(m.name) == "Fluid") v = {1000.0, 1e5, 0.0, 0.0, 7.0, 0.0, 0.0};
    CHECK_MSG(error_of(m, v).empty(), error_of(m, v));
    const MaterialParams p = m.to_params(v);
    CHECK(p.kind == m.kind && p.density == v[0] && p.sound_speed() > 0.0);
    CHECK(&material_model(m.kind) == &m);
    CHECK(may_join_mixture(m.kind, m.kind));
    CHECK(may_join_mixture(m.kind, MaterialKind::Fluid) == (m.fluid_phases || m.kind == MaterialKind::Fluid));
  }
  // The rows' defaults are the raw struct's where MaterialParams has one for the model
  // (C++ users constructing MaterialParams directly get the same fluid, snow and sand).
  {
    const MaterialParams raw;
    const MaterialParams fluid = find_material_model("Fluid")->to_params({1000.0, 1e5, 0.0, 0.0, 7.0, 0.0, 0.0});
    CHECK(fluid.gamma == raw.gamma && fluid.volume_relaxation == raw.volume_relaxation && fluid.tension == raw.tension);
    const MaterialModel& snow_model = *find_material_model("Snow");
    const MaterialParams snow = snow_model.to_params(defaults(snow_model));
    CHECK(snow.theta_c == raw.theta_c && snow.theta_s == raw.theta_s && snow.hardening == raw.hardening);
    const MaterialModel& sand_model = *find_material_model("Sand");
    const MaterialParams sand = sand_model.to_params(defaults(sand_model));
    CHECK(sand.inertial_number_i0 == raw.inertial_number_i0 && sand.volume_correction == raw.volume_correction);
    CHECK_NEAR(sand.friction_angle, raw.friction_angle, 1e-4);
  }
  // Fluid phases join NeoHookean, Sand, VonMises mixtures, not Snow; solids never join others.
  CHECK(!may_join_mixture(MaterialKind::Snow, MaterialKind::Fluid));
  CHECK(!may_join_mixture(MaterialKind::Sand, MaterialKind::VonMises));
  CHECK(!may_join_mixture(MaterialKind::Fluid, MaterialKind::Sand));
  const MaterialModel& sand = *find_material_model("Sand");
  std::vector<double> v = defaults(sand);
  v[3] = 95.0;
  CHECK_MSG(error_of(sand, v) == "friction_angle must be in (0.0, 90.0), got 95.0", error_of(sand, v));
  v = defaults(sand);
  v[8] = 20.0;
  v[9] = 1e-3;
  CHECK_MSG(error_of(sand, v) == "dynamic_friction_angle must be in (30.0, 90.0), got 20.0", error_of(sand, v));

  // The toy model.
  const MaterialModel toy = toy_model();
  const std::vector<double> tv = {1000.0, 1e5, 3e4, 0.0, 0.0};
  CHECK(error_of(toy, tv).empty());
  CHECK_MSG(error_of(toy, {1000.0, 1e4, 3e4, 0.0, 0.0}) == "bulk_modulus must be > 2/3 shear_modulus = 20000.0, got 10000.0",
            error_of(toy, {1000.0, 1e4, 3e4, 0.0, 0.0}));
  CHECK_MSG(error_of(toy, {1000.0, 1e5, -1.0, 0.0, 0.0}) == "shear_modulus must be > 0.0, got -1.0",
            error_of(toy, {1000.0, 1e5, -1.0, 0.0, 0.0}));
  const MaterialParams tp = toy.to_params(tv);
  // λ = K − 2G/3, μ = G: a uniform compression F = J^{1/3} I gives the Neo-Hookean
  // p = −[G (J^{2/3} − 1) + (K − 2G/3) log J] / J, ≈ −K log J / J for small strain.
  const double J = 0.99;
  const Mat<3> F = std::cbrt(J) * Mat<3>::Identity();
  const Mat<3> sigma = cauchy_stress<3>(tp, F, Mat<3>::Zero());
  const double p_exact = -(3e4 * (std::pow(J, 2.0 / 3.0) - 1.0) + (1e5 - 2e4) * std::log(J)) / J;
  CHECK_NEAR(-sigma.trace() / 3.0, p_exact, 1e-9 * std::abs(p_exact));
  CHECK_NEAR(-sigma.trace() / 3.0, -1e5 * std::log(J) / J, 1e-3 * std::abs(p_exact));
  CHECK_NEAR(tp.sound_speed(), std::sqrt((1e5 + 4.0 / 3.0 * 3e4) / 1000.0), 1e-12);
  CHECK(energy_density<3>(tp, F) > 0.0);
  CHECK(may_join_mixture(toy.kind, MaterialKind::Fluid));
  return mlsrk::test::report("test_material_models");
}
