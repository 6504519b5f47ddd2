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

locopush_add_test(NAME test_alloc_counter
  SOURCES test_alloc_counter.cpp
  LIBS Eigen3::Eigen)
