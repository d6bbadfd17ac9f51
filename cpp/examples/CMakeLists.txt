# The README's C++ quick start, built and run as a test.
add_executable(quick_start quick_start.cpp)
target_link_libraries(quick_start PRIVATE mlsrk_core)
add_test(NAME quick_start COMMAND quick_start)
