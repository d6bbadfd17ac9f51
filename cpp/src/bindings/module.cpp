// mlsrk._core: the compiled core. Private; mlsrk/__init__.py is the public surface.
#include <pybind11/pybind11.h>

namespace mlsrk::bind {
void bind_core(pybind11::module_& m);
void bind_solver(pybind11::module_& m);
void bind_plasticity(pybind11::module_& m);
}

PYBIND11_MODULE(_core, m) {
  m.doc() = "mlsrk compiled core (private; use the mlsrk package)";
  mlsrk::bind::bind_core(m);
  mlsrk::bind::bind_solver(m);
  mlsrk::bind::bind_plasticity(m);
}
