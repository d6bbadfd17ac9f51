// Return mappings (the laws of laws/, dispatched by return_mapping.hpp) of Snow, Sand (with and without cohesion and
// volume correction) and von Mises, 2D and 3D, over random trial states around the
// yield surface plus degenerate and inverted F_e:
//  - the result lies on or inside the yield surface (yield_function ≤ tol);
//  - a second projection changes nothing (F_e and J_p to round-off);
//  - a state inside the surface is returned bit for bit;
//  - the elastic energy at the trial state's hardening does not increase (Sand, von Mises:
//    always; Snow: when all singular values leave [1 − θc, 1 + θs] on one side; clamping
//    in both directions at once is not an energy projection, its increase is bounded here
//    by 2% of the trial energy and printed);
//  - every output is finite, J_p > 0.
#include <random>

#include "check.hpp"
#include "mlsrk/materials/return_mapping.hpp"

using namespace mlsrk;
using mlsrk::test::format;
using mlsrk::test::ScopedContext;

MaterialParams base(MaterialKind kind) {
  MaterialParams p;
  p.kind = kind;
  p.density = 1000.0;
  const double E = 1.4e5, nu = 0.2;  // Stomakhin et al. 2013's snow
  p.mu = E / (2.0 * (1.0 + nu));
  p.lambda = E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
  p.friction_angle = 30.0 * M_PI / 180.0;
  p.yield_stress = 2e3;
  return p;
}

template <int Dim>
void run(const char* name, const MaterialParams& p, std::mt19937& rng, double amplitude) {
  ScopedContext ctx(format("dim=%d %s", Dim, name));
  std::normal_distribution<double> g(0.0, 1.0);
  int inside = 0, projected = 0, mixed = 0;
  double mixed_increase = 0.0;
  std::uniform_real_distribution<double> uni(0.1, 1.0);
  const double stress_scale = p.kind == MaterialKind::Snow ? 1.0 : p.mu;
  for (int k = 0; k < 2000; ++k) {
    ScopedContext item(format("case %d", k));
    Mat<Dim> F = Mat<Dim>::Identity();
    const double amp = amplitude * uni(rng);
    for (int i = 0; i < Dim * Dim; ++i) F.data()[i] += amp * g(rng);
    // Sand is elastic only under pressure: bias half the corpus toward compression.
    if (p.kind == MaterialKind::Sand && k % 2 == 0) F *= 1.0 - 2.0 * amplitude;
    if (k % 50 == 0) F.col(0) *= 1e-12;          // nearly degenerate
    if (k % 50 == 1) F.col(Dim - 1) *= -1.0;     // inverted
    double Jp = (k % 3 == 0) ? 1.0 : std::exp(0.05 * std::abs(g(rng)));
    const Mat<Dim> F0 = F;
    const double Jp0 = Jp;
    const double f0 = yield_function<Dim>(p, F0);
    const double e0 = energy_density<Dim>(p, F0, Jp0);
    return_mapping<Dim>(p, 1e-4, F, Jp);
    CHECK(F.allFinite() && std::isfinite(Jp) && Jp > 0.0);
    const double f1 = yield_function<Dim>(p, F);
    CHECK_MSG(f1 <= 1e-9 * stress_scale, format("yield f = %g after projection", f1));
    // Energy at the trial hardening (the projection's own statement; snow's hardening
    // then changes with J_p, which is a material law, not the projection).
    const double e1 = energy_density<Dim>(p, F, Jp0);
    bool two_sided = false;
    if (p.kind == MaterialKind::Snow) {
      const Svd<Dim> s0 = signed_svd(F0);
      bool below = false, above = false;
      for (int i = 0; i < Dim; ++i) {
        below |= s0.sigma[i] < 1.0 - p.theta_c;
        above |= s0.sigma[i] > 1.0 + p.theta_s;
      }
      two_sided = below && above;
    }
    if (F0.determinant() > 1e-6) {
      if (two_sided) {
        ++mixed;
        mixed_increase = std::max(mixed_increase, (e1 - e0) / e0);
        CHECK_MSG(e1 <= 1.02 * e0, format("energy %g -> %g (two-sided clamp)", e0, e1));
      } else {
        CHECK_MSG(e1 <= e0 * (1.0 + 1e-12) + 1e-12 * stress_scale, format("energy %g -> %g", e0, e1));
      }
    }
    Mat<Dim> F2 = F;
    double Jp2 = Jp;
    return_mapping<Dim>(p, 1e-4, F2, Jp2);
    CHECK_MSG((F2 - F).norm() <= 1e-12 * (1.0 + F.norm()) && std::abs(Jp2 - Jp) <= 1e-12 * Jp,
              format("second projection moved F by %g, J_p by %g", (F2 - F).norm(), Jp2 - Jp));
    const bool sand_gain = p.kind == MaterialKind::Sand && p.volume_correction && Jp0 != 1.0;
    if (f0 < -1e-9 * stress_scale && F0.determinant() > 1e-6 && !sand_gain) {
      ++inside;
      CHECK_MSG(F == F0 && Jp == Jp0, "an elastic state was changed");
    } else if (f0 > 0.0) {
      ++projected;
    }
  }
  CHECK_MSG(inside > 100 && projected > 100, format("corpus: %d inside, %d projected", inside, projected));
  std::printf("dim=%d %-20s %4d inside, %4d projected", Dim, name, inside, projected);
  if (p.kind == MaterialKind::Snow)
    std::printf(", %d two-sided clamps, max energy increase %.2e of trial", mixed, mixed_increase);
  std::printf("\n");
}

// A sand state on the cone's shear side keeps its volume (no dilatancy, Klár et al.);
// at the apex it carries no stress: J_p takes the volume gain, which compression gives back.
template <int Dim>
void sand_volume(std::mt19937& rng) {
  ScopedContext ctx(format("dim=%d sand volume", Dim));
  MaterialParams p = base(MaterialKind::Sand);
  Mat<Dim> F = 1.02 * Mat<Dim>::Identity();  // pure expansion: apex, stress free
  double Jp = 1.0;
  return_mapping<Dim>(p, 1e-4, F, Jp);
  CHECK((F - Mat<Dim>::Identity()).norm() < 1e-14);
  CHECK_NEAR(Jp, std::pow(1.02, Dim), 1e-12);
  // Compress back by the same amount: the gain is used up, still stress free (to round-off).
  F = F / 1.02;
  return_mapping<Dim>(p, 1e-4, F, Jp);
  CHECK_NEAR(Jp, 1.0, 1e-12);
  CHECK((F - Mat<Dim>::Identity()).norm() < 1e-12);
  // Shear under pressure: det F_e unchanged by the projection.
  std::normal_distribution<double> g(0.0, 1.0);
  for (int k = 0; k < 100; ++k) {
    Mat<Dim> G = 0.97 * Mat<Dim>::Identity();
    G(0, 1) += 0.1 * g(rng);
    double J1 = 1.0;
    const double det0 = G.determinant();
    return_mapping<Dim>(p, 1e-4, G, J1);
    CHECK_NEAR(G.determinant(), det0, 1e-12);
    CHECK_NEAR(J1, 1.0, 1e-12);
  }
}

int main() {
  std::mt19937 rng(11);
  for (int dim : {2, 3}) {
    MaterialParams snow = base(MaterialKind::Snow);
    MaterialParams sand = base(MaterialKind::Sand);
    MaterialParams sand_c = sand;
    sand_c.cohesion = 1e3;
    MaterialParams sand_nc = sand;
    sand_nc.volume_correction = false;
    MaterialParams vm = base(MaterialKind::VonMises);
    if (dim == 2) {
      run<2>("snow", snow, rng, 0.03);
      run<2>("sand", sand, rng, 0.02);
      run<2>("sand cohesion", sand_c, rng, 0.02);
      run<2>("sand no correction", sand_nc, rng, 0.02);
      run<2>("von mises", vm, rng, 0.03);
      sand_volume<2>(rng);
    } else {
      run<3>("snow", snow, rng, 0.03);
      run<3>("sand", sand, rng, 0.02);
      run<3>("sand cohesion", sand_c, rng, 0.02);
      run<3>("sand no correction", sand_nc, rng, 0.02);
      run<3>("von mises", vm, rng, 0.03);
      sand_volume<3>(rng);
    }
  }
  return mlsrk::test::report("test_return_mapping");
}
