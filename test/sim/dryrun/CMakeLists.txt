# The dry run: the robot program's runner, stop sequence and allocation guard, ticking the
# closed loop (plant + simulated HAL + firmware) in real time.
add_executable(locopush_dryrun dryrun_main.cpp)
target_link_libraries(locopush_dryrun PRIVATE locopush_closed_loop locopush_robot_runtime locopush_alloc_guard)
target_compile_options(locopush_dryrun PRIVATE -Wall -Wextra -Werror)

# A short dry run must end by itself in Damping (exit 0) with no heap call after start.
add_test(NAME dryrun_short COMMAND locopush_dryrun --duration 0.5)
set_tests_properties(dryrun_short PROPERTIES LABELS tool
  PASS_REGULAR_EXPRESSION "loop: stopped after .*mode: damping.*heap after start: 0 allocations")

# The robot's log rows in the simulator's log.csv columns (the same text for the same row).
locopush_add_test(NAME test_log_csv_matches_sim SOURCES test_log_csv_matches_sim.cpp
  LIBS locopush_scenarios locopush_robot_runtime)

# A few seconds with the log's drain thread on: a row per tick, none dropped, the simulator's header.
find_program(LOCOPUSH_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(LOCOPUSH_PYTHON3 AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME dryrun_log
    COMMAND ${LOCOPUSH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_dryrun_log.py
            $<TARGET_FILE:locopush_dryrun> $<TARGET_FILE:locopush_sim> ${CMAKE_CURRENT_BINARY_DIR}/dryrun_log 3)
  set_tests_properties(dryrun_log PROPERTIES LABELS tool)
endif()
