find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_core MODULE
  module.cpp
  bind_core.cpp
  bind_approximation.cpp
  bind_materials.cpp
  bind_boundaries.cpp
  bind_phase_field.cpp
  bind_time_stepping.cpp
)
target_link_libraries(_core PRIVATE mlsrk_core)
install(TARGETS _core DESTINATION mlsrk)
