// Cubic B-spline kernel (docs/design.md §1): hand values of B and Φ, derivatives against
// central finite differences, normalization ∫B = 1 and ∫Φ = 1 in 2D and 3D; the Wendland C2
// kernel of the number-density pressure (number_density.hpp): W' against finite
// differences, W'/r against W' / r.
#include "mlsrk/approximation/kernel.hpp"
#include "mlsrk/materials/number_density.hpp"

#include <vector>

#include "check.hpp"

using namespace mlsrk;
using mlsrk::test::ScopedContext;
using mlsrk::test::format;

namespace {

// Composite Simpson rule on [-2, 2] with nodes on the integers, so it is exact for the
// piecewise cubic B (up to round-off).
std::vector<std::pair<double, double>> simpson_nodes(int intervals_per_unit) {
  const int n = 4 * intervals_per_unit;  // even
  const double h = 4.0 / n;
  std::vector<std::pair<double, double>> nodes;
  for (int i = 0; i <= n; ++i) {
    const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    nodes.emplace_back(-2.0 + i * h, w * h / 3.0);
  }
  return nodes;
}

void test_hand_values() {
  ScopedContext ctx("B hand values");
  const double tol = 1e-15;
  CHECK_NEAR(bspline3(0.0), 2.0 / 3.0, tol);
  CHECK_NEAR(bspline3(0.5), 23.0 / 48.0, tol);   // 2/3 − 1/4 + 1/16
  CHECK_NEAR(bspline3(-0.5), 23.0 / 48.0, tol);
  CHECK_NEAR(bspline3(1.0), 1.0 / 6.0, tol);
  CHECK_NEAR(bspline3(-1.0), 1.0 / 6.0, tol);
  CHECK_NEAR(bspline3(1.5), 1.0 / 48.0, tol);     // (1/2)³/6
  CHECK_NEAR(bspline3(-1.5), 1.0 / 48.0, tol);
  CHECK_NEAR(bspline3(0.25), 2.0 / 3.0 - 1.0 / 16.0 + 1.0 / 128.0, tol);
  CHECK(bspline3(2.0) == 0.0);                    // support is open: |q| < 2
  CHECK(bspline3(-2.0) == 0.0);
  CHECK(bspline3(2.5) == 0.0);
  CHECK(bspline3(-7.0) == 0.0);
  CHECK(bspline3(1.999) > 0.0);

  CHECK_NEAR(bspline3_derivative(0.0), 0.0, tol);
  CHECK_NEAR(bspline3_derivative(0.5), -0.625, tol);  // −2q + 1.5 q²
  CHECK_NEAR(bspline3_derivative(-0.5), 0.625, tol);
  CHECK_NEAR(bspline3_derivative(1.0), -0.5, tol);
  CHECK_NEAR(bspline3_derivative(1.5), -0.125, tol);  // −(2 − q)²/2
  CHECK_NEAR(bspline3_derivative(-1.5), 0.125, tol);
  CHECK(bspline3_derivative(2.0) == 0.0);
  CHECK(bspline3_derivative(3.0) == 0.0);
}

void test_phi_hand_values() {
  ScopedContext ctx("Phi hand values");
  const double tol = 1e-15;
  CHECK_NEAR(kernel_value<2>(Vec<2>(0.0, 0.0)), 4.0 / 9.0, tol);
  CHECK_NEAR(kernel_value<2>(Vec<2>(0.5, -1.0)), 23.0 / 48.0 / 6.0, tol);
  CHECK_NEAR(kernel_value<3>(Vec<3>(0.0, 0.0, 0.0)), 8.0 / 27.0, tol);
  CHECK_NEAR(kernel_value<3>(Vec<3>(1.5, -0.5, 1.0)), (1.0 / 48.0) * (23.0 / 48.0) / 6.0, tol);
  CHECK(kernel_value<2>(Vec<2>(0.1, 2.0)) == 0.0);
  CHECK(kernel_value<3>(Vec<3>(0.1, 0.2, -2.0)) == 0.0);

  // Gradient by hand: ∂Φ/∂r_0 = B'(r_0) B(r_1).
  Vec<2> g2;
  const double phi2 = kernel_value_gradient<2>(Vec<2>(0.5, 1.5), g2);
  CHECK_NEAR(phi2, 23.0 / 48.0 / 48.0, tol);
  CHECK_NEAR(g2[0], -0.625 / 48.0, tol);
  CHECK_NEAR(g2[1], -0.125 * 23.0 / 48.0, tol);
}

void test_bspline_fd() {
  ScopedContext ctx("B' vs central FD");
  const double h = 1e-6;
  // Includes the breakpoints 0, ±1, ±2: B is C², so the central difference is O(h²) there too.
  for (int i = -260; i <= 260; ++i) {
    const double q = i * 0.01 + 0.0013 * (i % 7);
    ScopedContext c(format("q=%.6f", q));
    const double fd = (bspline3(q + h) - bspline3(q - h)) / (2.0 * h);
    CHECK_NEAR(bspline3_derivative(q), fd, 1e-9);
  }
}

template <int Dim>
void test_phi_fd() {
  ScopedContext ctx(format("Phi gradient vs central FD, dim=%d", Dim));
  const double h = 1e-6;
  unsigned state = 12345u;
  auto uniform = [&]() {  // deterministic LCG in [-2.3, 2.3)
    state = state * 1664525u + 1013904223u;
    return 4.6 * (state / 4294967296.0) - 2.3;
  };
  for (int n = 0; n < 500; ++n) {
    Vec<Dim> r;
    for (int k = 0; k < Dim; ++k) r[k] = uniform();
    Vec<Dim> grad;
    const double phi = kernel_value_gradient<Dim>(r, grad);
    CHECK(phi == kernel_value<Dim>(r));
    for (int k = 0; k < Dim; ++k) {
      ScopedContext c(format("sample %d axis %d", n, k));
      Vec<Dim> rp = r, rm = r;
      rp[k] += h;
      rm[k] -= h;
      const double fd = (kernel_value<Dim>(rp) - kernel_value<Dim>(rm)) / (2.0 * h);
      CHECK_NEAR(grad[k], fd, 1e-9);
    }
  }
}

void test_bspline_moments() {
  ScopedContext ctx("B moments");
  double m0 = 0.0, m1 = 0.0, m2 = 0.0;
  for (const auto& [q, w] : simpson_nodes(8)) {
    m0 += w * bspline3(q);
    m1 += w * q * bspline3(q);
    m2 += w * q * q * bspline3(q);
  }
  CHECK_NEAR(m0, 1.0, 1e-14);        // normalization
  CHECK_NEAR(m1, 0.0, 1e-14);        // symmetry
  CHECK_NEAR(m2, 1.0 / 3.0, 1e-14);  // variance of the cubic B-spline (4 × 1/12)
}

template <int Dim>
void test_phi_integral() {
  ScopedContext ctx(format("integral of Phi, dim=%d", Dim));
  const auto nodes = simpson_nodes(Dim == 2 ? 8 : 4);
  const int n = static_cast<int>(nodes.size());
  double integral = 0.0;
  int total = 1;
  for (int k = 0; k < Dim; ++k) total *= n;
  for (int idx = 0; idx < total; ++idx) {
    Vec<Dim> r;
    double w = 1.0;
    int rest = idx;
    for (int k = 0; k < Dim; ++k) {
      r[k] = nodes[rest % n].first;
      w *= nodes[rest % n].second;
      rest /= n;
    }
    integral += w * kernel_value<Dim>(r);
  }
  CHECK_NEAR(integral, 1.0, 1e-13);
}

void test_radial_kernel() {
  const double inv_a = 1.0 / 0.013, h = 1e-7;
  for (double r : {0.0, 0.001, 0.006, 0.013, 0.02, 0.0259, 0.026, 0.03}) {
    ScopedContext ctx(format("r = %g", r));
    const double dW = radial_kernel_derivative(r, inv_a);
    if (r > h) {
      const double fd = (radial_kernel(r + h, inv_a) - radial_kernel(r - h, inv_a)) / (2 * h);
      CHECK_NEAR(dW, fd, 1e-5 * inv_a);
    }
    if (r > 0.0) CHECK_NEAR(radial_kernel_derivative_over_r(r, inv_a) * r, dW, 1e-13 * inv_a);
  }
  CHECK(radial_kernel_derivative_over_r(0.03, inv_a) == 0.0);  // outside the support 2a
  CHECK_NEAR(radial_kernel_derivative_over_r(0.0, inv_a), -5.0 * inv_a * inv_a, 1e-9);
}

}  // namespace

// Beyond the support (|r_k| >= 2 on some axis) Φ and ∇Φ are exactly zero, not small:
// pairs a list holds beyond the support (the box's corners, a skin) add exact zeros.
template <int Dim>
void test_zero_beyond_support() {
  ScopedContext ctx(format("dim %d, zero beyond the support", Dim));
  const double outside[] = {2.0, -2.0, std::nextafter(2.0, 3.0), 2.2, -2.5, 3.0, 1e3};
  const double inside[] = {0.0, 0.3, -1.0, 1.7, -1.99};
  for (double q : outside)
    for (double w : inside)
      for (int k = 0; k < Dim; ++k) {
        Vec<Dim> r = Vec<Dim>::Constant(w);
        r[k] = q;
        Vec<Dim> g;
        const double phi = kernel_value_gradient<Dim>(r, g);
        CHECK(phi == 0.0);
        CHECK(kernel_value<Dim>(r) == 0.0);
        for (int l = 0; l < Dim; ++l) CHECK(g[l] == 0.0);
      }
}

int main() {
  test_radial_kernel();
  test_hand_values();
  test_phi_hand_values();
  test_bspline_fd();
  test_phi_fd<2>();
  test_phi_fd<3>();
  test_bspline_moments();
  test_phi_integral<2>();
  test_phi_integral<3>();
  test_zero_beyond_support<2>();
  test_zero_beyond_support<3>();
  CHECK(kKernelSupport == 2.0);
  return mlsrk::test::report("test_kernel");
}
