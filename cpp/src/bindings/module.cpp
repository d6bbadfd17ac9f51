// mlsrk._core: the compiled core. Private; mlsrk/__init__.py is the public surface.
// One binding file per module of cpp/include/mlsrk (core, approximation, materials,
// boundaries, phase_field, time_stepping), registered in that order.
#include <pybind11/pybind11.h>

namespace mlsrk::bind {
void bind_core(pybind11::module_& m);
void bind_approximation(pybind11::module_& m);
void bind_materials(pybind11::module_& m);
void bind_boundaries(pybind11::module_& m);
void bind_phase_field(pybind11::module_& m);
void bind_time_stepping(pybind11::module_& m);
}

PYBIND11_MODULE(_core, m) {
  m.doc() = "mlsrk compiled core (private; use the mlsrk package)";
  mlsrk::bind::bind_core(m);
  mlsrk::bind::bind_approximation(m);
  mlsrk::bind::bind_materials(m);
  mlsrk::bind::bind_boundaries(m);
  mlsrk::bind::bind_phase_field(m);
  mlsrk::bind::bind_time_stepping(m);
}
