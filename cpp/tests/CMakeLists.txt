# C++ unit tests, one executable per concept, run with ctest.
set(MLSRK_CPP_TESTS
  test_kernel
  test_neighbor_grid
  test_neighbor_skin
  test_correction
  test_pair_table
  test_fused_correction
  test_threads
  test_svd
  test_return_mapping
  test_phase_field
  test_solver_params
  test_particle_fields
  test_material_models
)
foreach(name IN LISTS MLSRK_CPP_TESTS)
  add_executable(${name} ${name}.cpp check.hpp lattice.hpp)
  target_link_libraries(${name} PRIVATE mlsrk_core)
  add_test(NAME ${name} COMMAND ${name})
endforeach()
# test_threads exits with 77 when the core was built without OpenMP.
set_tests_properties(test_threads PROPERTIES SKIP_RETURN_CODE 77)
