// Solver parameter table (solver_params.hpp): every member of SolverParams has one row,
// defaults read through the table are the struct's and lie in their ranges, and
// check_solver_params names the parameter, the value and the range of a bad value.
#include <algorithm>
#include <set>
#include <stdexcept>
#include <string>

#include "check.hpp"
#include "mlsrk/time_stepping/solver_params.hpp"

using namespace mlsrk;

int main() {
  const auto& table = solver_param_table();
  // One row per member: no two rows share a name or a member, and the rows' members fill
  // sizeof(SolverParams) up to the padding after each int or bool (a member left out of
  // the table leaves a gap larger than that).
  std::set<std::string> names;
  std::vector<double SolverParams::*> reals;  // member pointers have == but no <
  int ints = 0, bools = 0;
  for (const auto& row : table) {
    mlsrk::test::ScopedContext ctx(row.name);
    CHECK(names.insert(row.name).second);
    if (row.is_real()) {
      const auto m = std::get<double SolverParams::*>(row.member);
      CHECK(std::find(reals.begin(), reals.end(), m) == reals.end());
      reals.push_back(m);
    }
    ints += row.is_int();
    bools += row.is_bool() || row.is_choice();
    CHECK(row.is_choice() || row.is_bool() || in_range(row, row.default_value()));
    CHECK(*row.doc != '\0');
  }
  const size_t covered = reals.size() * sizeof(double) + ints * sizeof(int) + bools * sizeof(bool);
  CHECK_MSG(covered <= sizeof(SolverParams) &&
                sizeof(SolverParams) < covered + sizeof(double) * (ints + bools),
            mlsrk::test::format("rows cover %zu of %zu bytes", covered, sizeof(SolverParams)));

  // Defaults through the table are the struct's.
  const SolverParams p;
  CHECK(find_solver_param("blending")->default_value() == p.blending);
  CHECK(find_solver_param("reorder_interval")->default_value() == p.reorder_interval);
  CHECK(find_solver_param("fluid_pressure")->default_value() == (p.number_density ? 1.0 : 0.0));
  CHECK(p.number_density);  // the default fluid pressure: the number-density share
  check_solver_params(p);  // the defaults pass

  // A bad value: the error names parameter, value and range.
  auto message = [](SolverParams q) -> std::string {
    try {
      check_solver_params(q);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  SolverParams q;
  q.blending = 1.5;
  CHECK_MSG(message(q) == "blending must be in [0.0, 1.0], got 1.5", message(q));
  q = SolverParams{};
  q.cfl = 0.0;
  CHECK_MSG(message(q) == "cfl must be in (0.0, 1.0], got 0.0", message(q));
  q = SolverParams{};
  q.guard = std::numeric_limits<double>::quiet_NaN();
  CHECK_MSG(message(q) == "guard must be >= 0.0, got nan", message(q));
  q = SolverParams{};
  q.kernel_scale = 0.5;
  CHECK_MSG(message(q).rfind("kernel_scale must be in [0.9, 4.0], got 0.5 (", 0) == 0, message(q));
  q = SolverParams{};
  q.reorder_interval = -1;
  CHECK_MSG(message(q) == "reorder_interval must be >= 0, got -1", message(q));
  // Python's repr.
  for (auto [v, text] : {std::pair{0.1, "0.1"}, {1e-3, "0.001"}, {40.0, "40.0"}, {1e5, "100000.0"},
                         {1e-5, "1e-05"}, {1e16, "1e+16"}, {-0.0, "-0.0"}, {123.456, "123.456"},
                         {2.5e-2, "0.025"}, {1.0 / 3.0, "0.3333333333333333"}})
    CHECK_MSG(format_number(v) == text, format_number(v) + " for " + text);
  return mlsrk::test::report("test_solver_params");
}
