# Test support: the shared CppUTest main and the heap-call counter.
add_library(locopush_alloc_counter STATIC alloc_counter.cpp)
target_include_directories(locopush_alloc_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_options(locopush_alloc_counter INTERFACE
  "LINKER:--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=free"
  "LINKER:--wrap=posix_memalign,--wrap=aligned_alloc,--wrap=memalign")

# For programs without CppUTest: operator new/delete through malloc/free, so they are counted.
add_library(locopush_alloc_counter_new OBJECT operator_new.cpp)

add_library(locopush_test_main STATIC test_main.cpp)
target_link_libraries(locopush_test_main PUBLIC PkgConfig::CPPUTEST locopush_alloc_counter)
target_compile_definitions(locopush_test_main PUBLIC CPPUTEST_MEM_LEAK_DETECTION_DISABLED)

# The tests' precompiled header: built once here, with the flags locopush_add_test gives a
# test, and reused by every test (REUSE_FROM). GCC only uses a precompiled header made with the
# same -f/-O options; if it refuses one, it reads the headers instead (slower, same result).
option(LOCOPUSH_TEST_PCH "Precompile the tests' common headers once per build" ON)
if(LOCOPUSH_TEST_PCH)
  add_library(locopush_test_pch OBJECT test_pch.cpp)
  target_link_libraries(locopush_test_pch PRIVATE locopush_test_main Eigen3::Eigen)
  locopush_test_flags(locopush_test_pch)
  target_precompile_headers(locopush_test_pch PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test_pch.hpp)
endif()

locopush_add_test(NAME test_alloc_counter
  SOURCES test_alloc_counter.cpp
  LIBS Eigen3::Eigen)
