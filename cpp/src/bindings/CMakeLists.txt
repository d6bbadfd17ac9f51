find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_core MODULE
  module.cpp
  bind_core.cpp
  bind_solver.cpp
  bind_plasticity.cpp
)
target_link_libraries(_core PRIVATE mlsrk_core)
install(TARGETS _core DESTINATION mlsrk)
