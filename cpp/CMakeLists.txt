# The core library: one concept per file, instantiated for 2D and 3D, in one folder per module
# (core, approximation, materials, boundaries, phase_field, time_stepping) under include/mlsrk/
# (headers, included as "mlsrk/<module>/X.hpp") and src/ (the modules that have sources).
add_library(mlsrk_core STATIC
  src/approximation/neighbor_grid.cpp
  src/approximation/neighbor_skin.cpp
  src/approximation/correction.cpp
  src/approximation/fused_correction.cpp
  src/approximation/pair_table.cpp
  src/approximation/shape_functions.cpp
  src/phase_field/phase_field.cpp
  src/time_stepping/solver.cpp
  src/time_stepping/implicit_step.cpp
  src/time_stepping/total_lagrangian.cpp
)
target_include_directories(mlsrk_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mlsrk_core PUBLIC Eigen3::Eigen)
if(OpenMP_CXX_FOUND)
  target_link_libraries(mlsrk_core PUBLIC OpenMP::OpenMP_CXX)
endif()
# Bit-identical results for any thread count need IEEE semantics: no -ffast-math, no
# contraction differences between code paths.
target_compile_options(mlsrk_core PUBLIC $<$<CXX_COMPILER_ID:GNU,Clang>:-O3 -ffp-contract=off -Wall>)
target_compile_definitions(mlsrk_core PUBLIC EIGEN_DONT_PARALLELIZE)
# MLSRK_NATIVE: vector units of the build machine. -ffp-contract=off above still holds for
# mlsrk's code, but Eigen's products use FMA instructions where the CPU has them, so native
# and portable builds agree to round-off (each is bit-identical across thread counts).
if(MLSRK_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native MLSRK_HAS_MARCH_NATIVE)
  if(MLSRK_HAS_MARCH_NATIVE)
    target_compile_options(mlsrk_core PUBLIC -march=native)
  else()
    message(WARNING "mlsrk: MLSRK_NATIVE=ON but the compiler does not take -march=native")
  endif()
endif()
message(STATUS "mlsrk: MLSRK_NATIVE=${MLSRK_NATIVE}")

if(MLSRK_BUILD_PYTHON)
  add_subdirectory(src/bindings)
endif()
if(MLSRK_BUILD_TESTS)
  add_subdirectory(tests)
  add_subdirectory(examples)
endif()
