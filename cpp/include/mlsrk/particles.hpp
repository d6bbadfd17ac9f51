#pragma once
// Particle state as a structure of arrays (one contiguous std::vector per field), so each
// pass streams only the fields it reads and Python sees every field as a NumPy view.
// Matrices are Eigen column-major: F[i](r, c) sits at r + Dim·c inside particle i's block.
#include <algorithm>
#include <vector>

#include "mlsrk/parallel.hpp"
#include "mlsrk/mixture.hpp"
#include "mlsrk/types.hpp"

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
  std::vector<Index> id;         // index at creation; storage order changes on reordering

  Index size() const { return static_cast<Index>(x.size()); }

  void append(const Vec<Dim>& xi, const Vec<Dim>& ui, double Vi, double rho, std::int32_t mat,
              bool is_kinematic = false, const Concentration& ci = Concentration::UnitX()) {
    kinematic.push_back(is_kinematic ? 1 : 0);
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

  // Applies new[k] = old[order[k]] to every field, writing back into the same buffers so
  // that NumPy views stay valid.
  void permute(const std::vector<Index>& order) {
    permute_field(x, order);
    permute_field(u, order);
    permute_field(V, order);
    permute_field(V0, order);
    permute_field(m, order);
    permute_field(F, order);
    permute_field(Jp, order);
    permute_field(Jr, order);
    permute_field(c, order);
    permute_field(nd_ref, order);
    permute_field(sigma, order);
    permute_field(L, order);
    permute_field(material, order);
    permute_field(kinematic, order);
    permute_field(id, order);
  }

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

}  // namespace mlsrk
