# The dry run: the robot program's runner, stop sequence and allocation guard, ticking the
# closed loop (plant + simulated HAL + firmware) in real time.
add_executable(locopush_dryrun dryrun_main.cpp)
target_link_libraries(locopush_dryrun PRIVATE locopush_closed_loop locopush_robot_runtime locopush_alloc_guard)
target_compile_options(locopush_dryrun PRIVATE -Wall -Wextra -Werror)

# A short dry run must end by itself in Damping (exit 0) with no heap call after start.
add_test(NAME dryrun_short COMMAND locopush_dryrun --duration 0.5)
set_tests_properties(dryrun_short PROPERTIES LABELS tool
  PASS_REGULAR_EXPRESSION "loop: stopped after .*mode: damping.*heap after start: 0 allocations")
