// Bindings of the phase_field module: PhaseFieldParams and its enums (phase_field.hpp);
// the solver's phase-field methods are bound with the solver (bind_time_stepping.cpp).
#include <pybind11/pybind11.h>

#include "mlsrk/phase_field/phase_field.hpp"

namespace mlsrk::bind {

namespace py = pybind11;

void bind_phase_field(py::module_& m) {
  py::enum_<FreeEnergy>(m, "FreeEnergy")
      .value("DoubleWell", FreeEnergy::DoubleWell)
      .value("Quadratic", FreeEnergy::Quadratic);
  py::enum_<Mobility>(m, "Mobility")
      .value("Constant", Mobility::Constant)
      .value("Degenerate", Mobility::Degenerate);
  py::enum_<PhaseIntegrator>(m, "PhaseIntegrator")
      .value("Euler", PhaseIntegrator::Euler)
      .value("Rkl2", PhaseIntegrator::Rkl2);
  py::class_<PhaseFieldParams>(m, "PhaseFieldParams")
      .def(py::init<>())
      .def_readwrite("enabled", &PhaseFieldParams::enabled)
      .def_readwrite("phases", &PhaseFieldParams::phases)
      .def_readwrite("kappa", &PhaseFieldParams::kappa)
      .def_readwrite("barrier", &PhaseFieldParams::barrier)
      .def_readwrite("mobility", &PhaseFieldParams::mobility)
      .def_readwrite("mobility_floor", &PhaseFieldParams::mobility_floor)
      .def_readwrite("free_energy", &PhaseFieldParams::free_energy)
      .def_readwrite("mobility_model", &PhaseFieldParams::mobility_model)
      .def_readwrite("integrator", &PhaseFieldParams::integrator)
      .def_readwrite("stabilization", &PhaseFieldParams::stabilization)
      .def_readwrite("safety", &PhaseFieldParams::safety);
}

}  // namespace mlsrk::bind
