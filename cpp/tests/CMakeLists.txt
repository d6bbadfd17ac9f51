# C++ unit tests, one executable per concept, in the module folder of what they test
# (as include/mlsrk/<module>/), run with ctest. check.hpp and lattice.hpp are shared.
set(MLSRK_CPP_TESTS
  core/test_particle_fields
  approximation/test_kernel
  approximation/test_neighbor_grid
  approximation/test_neighbor_skin
  approximation/test_correction
  approximation/test_pair_table
  approximation/test_fused_correction
  approximation/test_threads
  materials/test_svd
  materials/test_return_mapping
  materials/test_material_models
  materials/test_material_laws
  phase_field/test_phase_field
  time_stepping/test_solver_params
  time_stepping/test_connected_components
)
foreach(path IN LISTS MLSRK_CPP_TESTS)
  get_filename_component(name ${path} NAME)
  add_executable(${name} ${path}.cpp check.hpp lattice.hpp)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE mlsrk_core)
  add_test(NAME ${name} COMMAND ${name})
endforeach()
# test_threads exits with 77 when the core was built without OpenMP.
set_tests_properties(test_threads PROPERTIES SKIP_RETURN_CODE 77)
