# Reference QP solver, random OCP generators and the OCP text dump format (host/test code:
# the standard library and dynamic Eigen are fine here). Users include
# "test/mpc/reference/<header>.hpp".
add_library(locopush_qp_reference STATIC
  ocp_problem.cpp
  reference_qp.cpp
  random_ocp.cpp
  ocp_text.cpp)
target_include_directories(locopush_qp_reference PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(locopush_qp_reference PUBLIC Eigen3::Eigen)
# In Release builds -O1: the suites' reference solves take as long as at -O3 (test_stage2_qp
# 8.5 s either way), and reference_qp.cpp compiles in 12 s and 0.9 GB instead of 16 s and 1.0 GB.
target_compile_options(locopush_qp_reference PRIVATE -Wall -Wextra -Wshadow $<$<CONFIG:Release>:-O1>)

locopush_add_test(NAME test_qp_reference
  SOURCES test_reference_qp.cpp
  LIBS locopush_qp_reference
  LABELS unit)

# The dense reference solver is only a test oracle, but suites run it thousands of times, so
# it stays optimised in Debug builds (assertions stay on: NDEBUG is not defined there).
# Caveat: Eigen's heavy kernels (GEMM/GEMV, factorisations) are templates; in a static link
# the linker keeps the first copy it meets, which is the one in the test's own objects. A
# consumer compiled at -O0 that uses dynamic Eigen products therefore slows the reference
# ~25x. Consumers that solve many reference problems in Debug builds should compile with the
# same option (as test_qp_reference does below).
# It is not what the sanitizers are for either (they check the firmware's code): under the
# asan preset it is built uninstrumented, with line tables only (133 s to compile there
# instrumented with full debug information, 28 s like this).
set(LOCOPUSH_REFERENCE_DEBUG_OPT $<$<CONFIG:Debug>:-O2> $<$<BOOL:${LOCOPUSH_SANITIZE}>:-fno-sanitize=all -g1>)
target_compile_options(locopush_qp_reference PRIVATE ${LOCOPUSH_REFERENCE_DEBUG_OPT})
target_compile_options(test_qp_reference PRIVATE ${LOCOPUSH_REFERENCE_DEBUG_OPT})
