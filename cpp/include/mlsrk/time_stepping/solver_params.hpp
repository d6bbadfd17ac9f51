#pragma once
// Solver parameters, declared once. The struct is what the passes read; the table
// (solver_param_table) gives each member its name, allowed range, unit and doc, and is
// what the bindings, mlsrk.Simulation's keyword arguments, the scene files' [solver] keys
// and the results files' attributes iterate. Defaults are the struct's initializers,
// read through the table, so that C++ and Python cannot disagree. The method behind each
// parameter: docs/design.md §1 (kernel), §3 (the scheme), §5.1 (number density), §6 (walls).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

namespace mlsrk {

struct SolverParams {
  double spacing = 0.01;
  double kernel_scale = 0.99;
  double regularization = 1e-3;
  double guard = 1e-3;
  bool conservative = true;
  double blending = 0.98;
  double filter = 0.3;
  double grain_contact = 1.0;
  bool number_density = true;  // the table's fluid_pressure: "galerkin" (false) or "number_density"
  double cfl = 0.4;
  double dt_max = 1e-2;
  double mass_floor = 0.5;
  double contact_distance = 0.5;
  int reorder_interval = 50;
  double neighbor_skin = 0.2;
  double shifting = 0.0;
  double damping = 0.0;
  bool implicit = false;  // the table's time_integration: "explicit" (false) or "implicit"
  double implicit_tolerance = 1e-4;
  int implicit_max_iterations = 200;
  double hourglass = 10.0;  // α of the total-Lagrangian hourglass control (total_lagrangian.hpp)
};

// One row of the table. Numbers lie in [lo, hi] (an end open where marked; hi = ∞ for
// no upper bound). A choice is a bool member chosen by name: choices[0] ↔ false.
struct SolverParamInfo {
  using Member = std::variant<double SolverParams::*, int SolverParams::*, bool SolverParams::*>;
  const char* name;
  Member member;
  double lo = 0.0, hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  const char* unit = "";
  const char* doc = "";
  std::vector<std::string> choices = {};  // non-empty: a choice between two names
  const char* note = "";                  // why the range, appended to range errors

  bool is_real() const { return std::holds_alternative<double SolverParams::*>(member); }
  bool is_int() const { return std::holds_alternative<int SolverParams::*>(member); }
  bool is_bool() const { return std::holds_alternative<bool SolverParams::*>(member) && choices.empty(); }
  bool is_choice() const { return !choices.empty(); }
  // "real", "int", "bool" or "choice".
  const char* kind() const {
    return is_choice() ? "choice" : is_bool() ? "bool" : is_int() ? "int" : "real";
  }
  // The value as a number (a bool or choice as 0/1).
  double get(const SolverParams& p) const {
    return std::visit([&](auto m) { return static_cast<double>(p.*m); }, member);
  }
  void set(SolverParams& p, double v) const {
    std::visit([&](auto m) { p.*m = static_cast<std::remove_reference_t<decltype(p.*m)>>(v); }, member);
  }
  double default_value() const { return get(SolverParams{}); }
};

inline const std::vector<SolverParamInfo>& solver_param_table() {
  constexpr double inf = std::numeric_limits<double>::infinity();
  static const std::vector<SolverParamInfo> table = {
      {"spacing", &SolverParams::spacing, 0.0, inf, true, false, "m",
       "particle spacing Δx: sampling of shapes, kernel scale and time step"},
      {"kernel_scale", &SolverParams::kernel_scale, 0.9, 4.0, false, false, "a/Δx",
       "kernel scale a in spacings; support |x_i − x|_k < 2a (docs/design.md §1); 0.99 "
       "keeps the lattice's second ring (at 2Δx) out of the support of a body compressed by "
       "less than 1 % (docs/design.md §13)", {},
       "below 0.9 spacings the kernel support holds too few neighbours: an elastic block on "
       "a jittered lattice blows up within 0.4 s"},
      {"regularization", &SolverParams::regularization, 0.0, inf, false, false, "1",
       "ε of the moment matrix's linear block (docs/design.md §1)"},
      {"guard", &SolverParams::guard, 0.0, inf, false, false, "1",
       "conditioning guard of the moment matrix where a neighbourhood degenerates "
       "(correction.hpp, docs/design.md §1)"},
      {"conservative", &SolverParams::conservative, 0.0, 1.0, false, false, "",
       "true: the momentum-conserving scheme of docs/design.md §3 (particle mass, exact linear "
       "gradients, positions moved with u + δ, blending projected free of net momentum per "
       "connected component): Σ m u and Σ x × m u kept to round-off by every pass but gravity, "
       "walls, colliders and damping (1e-15 over 1000 steps of a tumbling jittered body, "
       "against 3e-5 and 3e-2 with false); false: the talk's scheme (lumped mass, positions "
       "moved with u^h)"},
      {"blending", &SolverParams::blending, 0.0, 1.0, false, false, "1",
       "α_b: u ← α_b u + (1 − α_b) u^h each step at the explicit wave bound, a share in proportion "
       "to Δt in shorter steps (1: no blending; lower damps noise). With the "
       "conservative scheme and the pair filter a μ(I) sand layer is steady 7.7 / 0.0 % below "
       "Bagnold's mean speed at dx = 0.01 / 0.005 (benchmarks/sand_mu_i.py; docs/design.md §3)"},
      {"filter", &SolverParams::filter, 0.0, 10.0, false, false, "1",
       "pair velocity filter rate (0: off): central impulses relax the part of neighbours' "
       "normal relative velocity the linear field does not reproduce, at the rate filter · c/a, "
       "between particles of materials that flow (fluids, snow, sand, clay; not NeoHookean); "
       "conserves both momenta and never adds energy to a pair (hourglass damping, "
       "Ganzenmüller 2015). 0.3 halves to quarters the lone splash particles and keeps a "
       "sheared μ(I) sand layer steady (docs/design.md §3)"},
      {"grain_contact", &SolverParams::grain_contact, 0.0, 10.0, false, false, "1",
       "κ of the contact between sand particles (0: off): pairs closer than 0.8 Δx push "
       "apart with the stiffness κ (λ + 2μ) Δx^(d−2) and a dashpot at 0.7 of critical "
       "damping removes their normal relative velocity; with it on, sand particles move "
       "with u (not u + δ) and one with no other particle within 1.3 Δx carries no stress. "
       "Central pair terms: both momenta kept. Mixtures are not affected. 1 (default) keeps "
       "a collapsing column's deposit area within 4 % of the column's, no particle pairs, "
       "and brings it to rest; 0 is the continuum alone (the column paired up and lost "
       "area; grain_contact.hpp, docs/design.md §7)", {},
       "above 10 the contact spring's frequency leaves the explicit step's bound"},
      {"fluid_pressure", &SolverParams::number_density, 0.0, 1.0, false, false, "",
       "\"number_density\" (the default: J blends the rate form J̇ = J tr L with the "
       "configuration's V_i = C/Σ_j W_ij and a share 0.2 of the pressure acts through central "
       "pair forces, Hu & Adams 2006, so a resting column holds still) or \"galerkin\" (the "
       "talk's: J from the rate form alone, the whole pressure through the Galerkin force); "
       "docs/design.md §5.1",
       {"galerkin", "number_density"}},
      {"cfl", &SolverParams::cfl, 0.0, 1.0, true, false, "1",
       "Courant factor: Δt ≤ cfl Δx / (c + |u|)"},
      {"dt_max", &SolverParams::dt_max, 0.0, inf, true, false, "s", "largest time step"},
      {"mass_floor", &SolverParams::mass_floor, 0.0, 1.0, true, false, "1",
       "lumped mass ≥ mass_floor · m_i (the talk's scheme only, conservative = false)"},
      {"contact_distance", &SolverParams::contact_distance, 0.0, inf, false, false, "Δx",
       "particles within this many spacings of a wall or collider get its contact "
       "condition (no motion into it; sticky: its velocity); Coulomb friction acts on the "
       "particles within the kernel support 2a of it, per contact patch (docs/design.md §6)"},
      {"reorder_interval", &SolverParams::reorder_interval, 0.0, inf, false, false, "steps",
       "steps between reorderings of the particle storage in cell order (0: never)"},
      {"neighbor_skin", &SolverParams::neighbor_skin, 0.0, 1.0, false, false, "2a",
       "skin of the neighbour lists, a fraction of the support 2a (0: lists rebuilt every "
       "step): candidates within 2a (1 + skin) are found once and filtered to the support "
       "each step until a particle or wall image has moved more than a · skin along an axis "
       "(or storage is reordered, particles or obstacles change); the lists, hence the "
       "results, are the same bits as without a skin (neighbor_skin.hpp). In a distributed run "
       "it is also the halo's margin (docs/distributed.md). Not used along periodic axes shorter "
       "than 12a (1 + skin)"},
      {"shifting", &SolverParams::shifting, 0.0, 100.0, false, false, "1",
       "particle-shifting coefficient β for fluids (0: off): particles also move with "
       "u_s = −β a U_max ∇C, C = Σ_j V_j W_ij, toward a uniform distribution (Lind et al. 2012, "
       "JCP 231; scaled as Sun et al. 2017); gated off near free surfaces; the per-step "
       "diffusion β a U_max Δt is capped at 0.4 a² (stability), so large β saturates"},
      {"damping", &SolverParams::damping, 0.0, inf, false, false, "1/s",
       "mass-proportional velocity damping rate c: du/dt = f/m + g − c u, integrated "
       "implicitly (any c is stable); for quasi-static problems (dynamic relaxation); it slows "
       "every motion relative to the fixed frame (free fall ends at g/c). 0: off"},
      {"time_integration", &SolverParams::implicit, 0.0, 1.0, false, false, "",
       "\"explicit\" (the default: Δt ≤ cfl Δx/(c + |u|), the viscous limit Δx²/(4dν) and "
       "0.25 √(Δx/g)) or \"implicit\" (pressure, viscosity and elastic stress by a linearly "
       "implicit θ-step, θ = 0.6, solved with conjugate gradients, so Δt ≤ cfl Δx/|u| and "
       "0.25 √(Δx/g) only, growing from the explicit limit by at most 1.1× per step; plastic "
       "materials keep their elastic wave limit; implicit_step.hpp, docs/design.md §11)",
       {"explicit", "implicit"}},
      {"implicit_tolerance", &SolverParams::implicit_tolerance, 0.0, 1.0, true, true, "1",
       "relative residual ‖r‖/‖b‖ at which the implicit step's conjugate gradients stop, "
       "once every row's velocity error is also within this share of the largest velocity "
       "change (without that row test a lone splash particle's row stayed unconverged and "
       "the default scene ran away; docs/design.md §11)"},
      {"implicit_max_iterations", &SolverParams::implicit_max_iterations, 1.0, inf, false, false, "",
       "conjugate-gradient iterations per implicit step; a step that has not reached "
       "implicit_tolerance by then stops the run with an error naming the step"},
      {"hourglass", &SolverParams::hourglass, 0.0, 100.0, false, false, "1",
       "α of the hourglass control of bodies added with formulation=\"lagrangian\": central "
       "pair forces α E V0_i V0_j W/|X_ij|² on the part of x_j − x_i that F_i (X_j − X_i) does "
       "not predict (Ganzenmüller 2015; zero for affine motions, both momenta kept; "
       "total_lagrangian.hpp, docs/design.md §12). 0: off (the strip's columns pair up, a "
       "twisted bar loses 2/3 of its torque after 4 rad); 1–2 let a vibrating plate gain "
       "energy; 10 (default) gives the plate period within 1.3 % of plane-strain FE; 300 is "
       "unstable at the acoustic step"},
  };
  return table;
}

inline const SolverParamInfo* find_solver_param(const std::string& name) {
  for (const auto& info : solver_param_table())
    if (name == info.name) return &info;
  return nullptr;
}

// v as Python's repr writes it (the shortest decimal that reads back as v, "0.5", "40.0",
// "1e-05", "nan"), so that C++ and Python errors quote values alike.
inline std::string format_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[40];
  for (int p = 1; p <= 17; ++p) {
    std::snprintf(buf, sizeof buf, "%.*e", p - 1, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  std::string s(buf);
  const bool negative = s[0] == '-';
  if (negative) s.erase(0, 1);
  const size_t e = s.find('e');
  const int exp = std::atoi(s.c_str() + e + 1);
  std::string digits = s.substr(0, 1) + (e > 2 ? s.substr(2, e - 2) : "");
  while (digits.size() > 1 && digits.back() == '0') digits.pop_back();
  const int n = static_cast<int>(digits.size());
  std::string out;
  if (exp < -4 || exp >= 16) {
    out = digits.substr(0, 1) + (n > 1 ? "." + digits.substr(1) : "");
    std::snprintf(buf, sizeof buf, "e%c%02d", exp < 0 ? '-' : '+', std::abs(exp));
    out += buf;
  } else if (exp < 0) {
    out = "0." + std::string(-exp - 1, '0') + digits;
  } else if (n <= exp + 1) {
    out = digits + std::string(exp + 1 - n, '0') + ".0";
  } else {
    out = digits.substr(0, exp + 1) + "." + digits.substr(exp + 1);
  }
  return (negative ? "-" : "") + out;
}

// The allowed range as the errors quote it: "> 0", ">= 0", "in (0, 1]", "true or false".
inline std::string range_text(double lo, double hi, bool lo_open, bool hi_open, bool integer = false) {
  auto text = [&](double v) { return integer ? std::to_string(static_cast<long long>(v)) : format_number(v); };
  if (std::isinf(hi)) return (lo_open ? "> " : ">= ") + text(lo);
  return std::string("in ") + (lo_open ? "(" : "[") + text(lo) + ", " + text(hi) + (hi_open ? ")" : "]");
}

inline std::string range_text(const SolverParamInfo& info) {
  if (info.is_bool()) return "true or false";
  if (info.is_choice()) return "\"" + info.choices[0] + "\" or \"" + info.choices[1] + "\"";
  return range_text(info.lo, info.hi, info.lo_open, info.hi_open, info.is_int());
}

inline bool in_range(const SolverParamInfo& info, double v) {
  if (!std::isfinite(v)) return false;
  const bool above_lo = info.lo_open ? v > info.lo : v >= info.lo;
  const bool below_hi = info.hi_open ? v < info.hi : v <= info.hi;
  return above_lo && below_hi;
}

// Throws std::invalid_argument naming the first parameter out of its range, its value and
// the range ("blending must be in [0, 1], got 1.5").
inline void check_solver_params(const SolverParams& p) {
  for (const auto& info : solver_param_table()) {
    if (info.is_bool() || info.is_choice()) continue;
    const double v = info.get(p);
    if (in_range(info, v)) continue;
    std::string msg = std::string(info.name) + " must be " + range_text(info) + ", got " +
                      (info.is_int() ? std::to_string(static_cast<long long>(v)) : format_number(v));
    if (*info.note) msg += std::string(" (") + info.note + ")";
    throw std::invalid_argument(msg);
  }
}

}  // namespace mlsrk
