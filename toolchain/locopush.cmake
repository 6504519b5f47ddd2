# Build rules shared by every locopush target. Included from the top-level CMakeLists.txt.

if(LOCOPUSH_SANITIZE)
  # vptr checks need RTTI, which the firmware libraries are built without.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=vptr -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize=vptr)
  # Eigen picks its allocator per translation unit: plain malloc, unless __SANITIZE_ADDRESS__
  # is defined. The test oracle is built uninstrumented (test/mpc/reference), so a matrix it
  # allocates could be freed by an instrumented test with the other allocator's free. One
  # allocator for every unit of this build.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=0)
endif()

# Flags for code that runs on the robot: firmware/, hal/, mpc/ and generated solvers.
# No exceptions, no RTTI, warnings are errors, Eigen may never touch the heap, and every
# function's stack use is written next to its object file (*.su, and the call graph *.ci with GCC)
# for the WCET report.
function(locopush_embedded_target target)
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Werror -Wshadow -Wnon-virtual-dtor -Wdouble-promotion
    -fno-exceptions -fno-rtti -fstack-usage
    # GCC also writes each object's call graph with stack sizes (*.ci): the WCET report walks it.
    $<$<CXX_COMPILER_ID:GNU>:-fcallgraph-info=su>)
  # PRIVATE: the checks guard the library's own code; tests and host tools that link it may
  # use dynamic Eigen.
  target_compile_definitions(${target} PRIVATE EIGEN_NO_MALLOC)
endfunction()

# locopush_host_tool(<targets...>)
# Host programs and test-only libraries whose own code is not what anything measures (report
# writers, sweeps, scanners, the test-only dense solver structure, and the programs that only
# drive the libraries: locopush_sim, locopush_compare, the scenarios, wcet_report): -O1 in
# Release builds, as the tests' own sources are. Not for anything whose speed is measured or
# matters: the firmware, solvers, plant and closed loop are libraries and stay at the preset's
# level, and so do the real-time dry run, mpc_bench and loop_bench. (An inline function
# that a program and a library both use is kept once by the linker, possibly the program's
# copy: at -O1, the library's calls of it would run -O1 code.)
function(locopush_host_tool)
  foreach(target ${ARGN})
    target_compile_options(${target} PRIVATE $<$<CONFIG:Release>:-O1>)
  endforeach()
endfunction()

# CppUTest comes through pkg-config: Debian's CMake package config for it is broken.
find_package(PkgConfig REQUIRED)
if(LOCOPUSH_BUILD_TESTS)
  pkg_check_modules(CPPUTEST REQUIRED IMPORTED_TARGET cpputest)
endif()

# locopush_unit_test_needs(<targets...>)
# The targets a test labelled "unit" runs. They become dependencies of the aggregate target
# locopush_unit_tests (top-level CMakeLists.txt), which is all the asan and aarch64 presets
# build: those presets run only the unit label, so the simulator, benchmarks and tools that
# only other labels use are not compiled there.
function(locopush_unit_test_needs)
  set_property(GLOBAL APPEND PROPERTY LOCOPUSH_UNIT_TEST_TARGETS ${ARGN})
endfunction()

# locopush_test_flags(<target>)
# A CppUTest executable's own compile options. A test's own sources are not its hot path (the
# code under test is in the libraries, built at the preset's level): at -O1 in Release builds a
# clean host workflow took 209 s instead of 223 s, and no test of the host suite got slower (22
# December, the idle 2-core VM). The tests' precompiled header is built with these too.
function(locopush_test_flags target)
  target_compile_options(${target} PRIVATE -Wall -Wextra $<$<CONFIG:Release>:-O1>)
endfunction()

# locopush_add_test(NAME <name> SOURCES <files...> [LIBS <targets...>] [LABELS <labels...>]
#                   [ARGS <args...>])
# One CppUTest executable, registered with CTest. Under a cross build, CTest runs it through
# CMAKE_CROSSCOMPILING_EMULATOR (qemu-aarch64). Every test links the allocation counter and
# the shared test main, and reuses the tests' precompiled header (test/support/test_pch.hpp).
# Label "unit" by default.
function(locopush_add_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS;LABELS;ARGS" ${ARGN})
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} locopush_test_main Eigen3::Eigen)
  locopush_test_flags(${T_NAME})
  if(TARGET locopush_test_pch)
    target_precompile_headers(${T_NAME} REUSE_FROM locopush_test_pch)
  endif()
  add_test(NAME ${T_NAME} COMMAND ${T_NAME} ${T_ARGS})
  set_tests_properties(${T_NAME} PROPERTIES LABELS "${T_LABELS}")
  if("unit" IN_LIST T_LABELS)
    locopush_unit_test_needs(${T_NAME})
  endif()
endfunction()
