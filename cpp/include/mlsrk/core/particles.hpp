#pragma once
// Particle state as a structure of arrays (one contiguous std::vector per field), so each
// pass streams only the fields it reads and Python sees every field as a NumPy view.
// Matrices are Eigen column-major: F[i](r, c) sits at r + Dim·c inside particle i's block.
#include <algorithm>
#include <type_traits>
#include <vector>

#include "mlsrk/core/parallel.hpp"
#include "mlsrk/core/particle_fields.hpp"
#include "mlsrk/core/types.hpp"
#include "mlsrk/materials/mixture.hpp"

namespace mlsrk {

template <int Dim>
struct ParticleData {
  std::vector<Vec<Dim>> x;       // position
  std::vector<Vec<Dim>> u;       // velocity
  std::vector<double> V;         // current volume (quadrature weight)
  std::vector<double> V0;        // rest volume
  std::vector<double> m;         // mass = ρ_rest V0
  std::vector<Mat<Dim>> F;       // elastic part F_e of F = F_e F_p F_r (F itself when elastic)
  std::vector<double> Jp;        // det F_p, plastic volume ratio (1 for elastic materials)
  std::vector<double> Jr;        // det F_r = ρ⁰_rest/ρ_rest(c), mixing volume ratio (1 unmixed)
  std::vector<Concentration> c;  // phase concentrations, Σ c = 1 (e_0 when unmixed)
  std::vector<double> nd_ref;    // number-density reference J/J_config (0: not yet set; number_density.hpp)
  std::vector<Mat<Dim>> sigma;   // Cauchy stress of the last step
  std::vector<Mat<Dim>> L;       // velocity gradient ∂u_α/∂x_β of the last step
  std::vector<std::int32_t> material;
  std::vector<std::uint8_t> kinematic;  // 1: moves with its prescribed velocity (clamps, drivers)
  std::vector<std::uint8_t> lagrangian;  // 1: total-Lagrangian formulation (total_lagrangian.hpp)
  std::vector<Vec<Dim>> X;       // reference position (where the particle was added)
  std::vector<Index> id;         // index at creation; storage order changes on reordering

  Index size() const { return static_cast<Index>(x.size()); }

  void append(const Vec<Dim>& xi, const Vec<Dim>& ui, double Vi, double rho, std::int32_t mat,
              bool is_kinematic = false, const Concentration& ci = Concentration::UnitX(),
              bool is_lagrangian = false) {
    kinematic.push_back(is_kinematic ? 1 : 0);
    lagrangian.push_back(is_lagrangian ? 1 : 0);
    X.push_back(xi);
    id.push_back(size());
    x.push_back(xi);
    u.push_back(ui);
    V.push_back(Vi);
    V0.push_back(Vi);
    m.push_back(rho * Vi);
    F.push_back(Mat<Dim>::Identity());
    Jp.push_back(1.0);
    Jr.push_back(1.0);
    c.push_back(ci);
    nd_ref.push_back(0.0);
    sigma.push_back(Mat<Dim>::Zero());
    L.push_back(Mat<Dim>::Zero());
    material.push_back(mat);
  }

  // n particles: rows past the old size are value-initialized (a distributed run's driver
  // then writes every field, python/mlsrk/distributed.py).
  void resize(Index n);
  // Keeps the rows `rows` in that order (new[k] = old[rows[k]]) and drops the others: a
  // distributed run's driver drops its halo and the particles that left its slab.
  void select(const std::vector<Index>& rows);

  // Applies new[k] = old[order[k]] to every field, writing back into the same buffers so
  // that NumPy views stay valid.
  void permute(const std::vector<Index>& order);

 private:
  template <class T>
  static void permute_field(std::vector<T>& v, const std::vector<Index>& order) {
    std::vector<T> tmp(v.size());
    const Index n = static_cast<Index>(order.size());
#pragma omp parallel for schedule(static) if (parallel_items(n))
    for (Index k = 0; k < n; ++k) tmp[k] = v[order[k]];
    std::copy(tmp.begin(), tmp.end(), v.begin());
  }
};

// Calls f(info, array) for every field of p, in the order of frames and checkpoints: the
// one list of the state fields that bindings, frames, checkpoints and reordering iterate.
template <class P, class F>
void for_each_field(P& p, F&& f) {
  using S = FieldShape;
  const FieldWhen plastic = FieldWhen::Plastic, mixture = FieldWhen::Mixture;
  f(ParticleFieldInfo{"positions", "", S::Vector, "m", "particle centre x"}, p.x);
  f(ParticleFieldInfo{"velocities", "velocity", S::Vector, "m/s", "particle velocity u"}, p.u);
  f(ParticleFieldInfo{"volumes", "volume", S::Scalar, "m^d", "current volume V (quadrature weight)"}, p.V);
  f(ParticleFieldInfo{"rest_volumes", "", S::Scalar, "m^d", "rest volume V0", true, FieldWhen::Always, true}, p.V0);
  f(ParticleFieldInfo{"masses", "", S::Scalar, "kg", "mass m = ρ_rest V0 (kg/m in 2D)", true, FieldWhen::Always, true}, p.m);
  f(ParticleFieldInfo{"F", "", S::Matrix, "1", "elastic part F_e of F = F_e F_p F_r (F when elastic)"}, p.F);
  f(ParticleFieldInfo{"stress", "stress", S::Matrix, "Pa", "Cauchy stress σ of the last step"}, p.sigma);
  f(ParticleFieldInfo{"velocity_gradient", "", S::Matrix, "1/s", "velocity gradient ∂u_α/∂x_β of the last step"}, p.L);
  f(ParticleFieldInfo{"material", "material", S::Scalar, "", "index of the particle's material (0, 1, ...)"}, p.material);
  f(ParticleFieldInfo{"kinematic", "", S::Scalar, "", "1: moves with its prescribed velocity (clamps, drivers)"}, p.kinematic);
  f(ParticleFieldInfo{"ids", "id", S::Scalar, "", "creation index of the particle (stable over the run; storage is reordered)"}, p.id);
  f(ParticleFieldInfo{"plastic_J", "plastic_J", S::Scalar, "1", "det F_p, plastic volume ratio (1 for elastic materials)", true, plastic}, p.Jp);
  f(ParticleFieldInfo{"mixing_J", "", S::Scalar, "1", "det F_r = ρ⁰_rest/ρ_rest(c), mixing volume ratio (1 unmixed)"}, p.Jr);
  f(ParticleFieldInfo{"concentrations", "concentration", S::Phases, "1", "phase fractions c (Σ c = 1; e_0 when unmixed)", true, mixture}, p.c);
  f(ParticleFieldInfo{"density_reference", "", S::Scalar, "1", "number-density reference ref of a fluid particle (0: set at the next step; number_density.hpp)"}, p.nd_ref);
  f(ParticleFieldInfo{"lagrangian", "", S::Scalar, "", "1: total-Lagrangian formulation, forces from the reference configuration (sim.add(..., formulation=\"lagrangian\"); total_lagrangian.hpp)"}, p.lagrangian);
  f(ParticleFieldInfo{"reference_positions", "", S::Vector, "m", "reference position X, where the particle was added (the total-Lagrangian formulation's configuration)"}, p.X);
}

template <int Dim>
void ParticleData<Dim>::resize(Index n) {
  for_each_field(*this, [&](const ParticleFieldInfo&, auto& v) { v.resize(static_cast<size_t>(n)); });
}

template <int Dim>
void ParticleData<Dim>::select(const std::vector<Index>& rows) {
  // In place when every row comes from at or after its new place (rows[k] ≥ k: a truncation,
  // or holes filled from the tail): row rows[k] is then read before anything overwrites it,
  // and the copy costs only the moved rows.
  bool in_place = true;
  for (size_t k = 0; k < rows.size() && in_place; ++k) in_place = rows[k] >= static_cast<Index>(k);
  for_each_field(*this, [&](const ParticleFieldInfo&, auto& v) {
    using T = typename std::decay_t<decltype(v)>::value_type;
    if (in_place) {
      for (size_t k = 0; k < rows.size(); ++k)
        if (rows[k] != static_cast<Index>(k)) v[k] = v[rows[k]];
      v.resize(rows.size());
      return;
    }
    std::vector<T> out(rows.size());
    for (size_t k = 0; k < rows.size(); ++k) out[k] = v[rows[k]];
    v.swap(out);
  });
}

template <int Dim>
void ParticleData<Dim>::permute(const std::vector<Index>& order) {
  for_each_field(*this, [&](const ParticleFieldInfo&, auto& v) { permute_field(v, order); });
}

}  // namespace mlsrk
