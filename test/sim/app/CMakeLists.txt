# The simulator's command line: scenarios, runs, metrics, files (locopush_scenarios), the
# locopush_sim and locopush_compare programs, their plot scripts, and their tests.
add_library(locopush_scenarios STATIC scenario.cpp sim_files.cpp app_paths.cpp)
target_link_libraries(locopush_scenarios PUBLIC locopush_closed_loop locopush_alloc_counter)
target_compile_options(locopush_scenarios PRIVATE -Wall -Wextra -Wshadow)
if(TARGET locopush_mujoco_plant)  # --plant mujoco (host builds with libmujoco-dev)
  target_link_libraries(locopush_scenarios PUBLIC locopush_mujoco_plant)
  target_compile_definitions(locopush_scenarios PRIVATE LOCOPUSH_HAVE_MUJOCO)
endif()
set_source_files_properties(app_paths.cpp PROPERTIES
  COMPILE_DEFINITIONS "LOCOPUSH_APP_SOURCE_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}\"")

# The sweep's sampling, plan and collection, compiled once for locopush_sweep and its test.
add_library(locopush_sweep_core STATIC sweep.cpp)
target_link_libraries(locopush_sweep_core PUBLIC locopush_scenarios)
target_compile_options(locopush_sweep_core PRIVATE -Wall -Wextra -Wshadow)

# The programs, in build/<preset>/bin with their plot scripts beside them. They link the heap
# counter's --wrap (through locopush_scenarios) and its operator new, as the tests do, so
# metrics.json's heap_allocs_after_init counts every heap call of the tick loop.
foreach(prog locopush_sim locopush_compare locopush_sweep)
  add_executable(${prog} ${prog}.cpp $<TARGET_OBJECTS:locopush_alloc_counter_new>)
  target_link_libraries(${prog} PRIVATE locopush_scenarios)
  target_compile_options(${prog} PRIVATE -Wall -Wextra -Wshadow)
  set_target_properties(${prog} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endforeach()
target_link_libraries(locopush_sweep PRIVATE locopush_sweep_core)
# The sweep's planning and the process pool are not a hot path; its runs are locopush_sim's.
locopush_host_tool(locopush_sweep_core locopush_sweep)
# The scenarios and the programs drive the loop and write its files; the firmware and the plant
# they run are the libraries', built at the project's level (S3 takes as long either way).
locopush_host_tool(locopush_scenarios locopush_sim locopush_compare)
foreach(script plot_run.py plot_compare.py animate_run.py plot_sweep.py)
  configure_file(${script} ${CMAKE_BINARY_DIR}/bin/${script} COPYONLY)
endforeach()

locopush_add_test(NAME test_sim_files SOURCES test_sim_files.cpp LIBS locopush_scenarios)
locopush_add_test(NAME test_sim_metrics SOURCES test_sim_metrics.cpp LIBS locopush_scenarios)
# locopush_sweep's sampling and plan (host only: label tool, not unit).
locopush_add_test(NAME test_sweep SOURCES test_sweep.cpp LIBS locopush_sweep_core LABELS tool)

# The programs themselves: a short run writes complete files; bad input exits 2 naming the line.
find_program(LOCOPUSH_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(LOCOPUSH_PYTHON3 AND NOT CMAKE_CROSSCOMPILING)
  add_test(NAME locopush_sim_smoke
    COMMAND ${LOCOPUSH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_sim_cli.py smoke
            $<TARGET_FILE:locopush_sim> ${CMAKE_CURRENT_BINARY_DIR}/smoke)
  add_test(NAME locopush_sim_bad_input
    COMMAND ${LOCOPUSH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_sim_cli.py bad-input
            $<TARGET_FILE:locopush_sim> ${CMAKE_CURRENT_BINARY_DIR}/bad_input)
  set_tests_properties(locopush_sim_smoke locopush_sim_bad_input PROPERTIES LABELS tool)
  # locopush_sweep (a short sweep, plan determinism, failed runs) and locopush_sim --animate.
  foreach(check short plan failures)
    add_test(NAME locopush_sweep_${check}
      COMMAND ${LOCOPUSH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_sweep.py ${check}
              $<TARGET_FILE:locopush_sweep> ${CMAKE_CURRENT_BINARY_DIR}/sweep_${check})
    set_tests_properties(locopush_sweep_${check} PROPERTIES LABELS tool)
  endforeach()
  add_test(NAME locopush_sim_animate
    COMMAND ${LOCOPUSH_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_sweep.py animate
            $<TARGET_FILE:locopush_sim> ${CMAKE_CURRENT_BINARY_DIR}/animate)
  set_tests_properties(locopush_sim_animate PROPERTIES LABELS tool)
endif()

# The scenarios' outcomes in closed loop (a few seconds each natively; not in the sanitizer or
# qemu suites, which run the shorter closed-loop tests of test/sim).
locopush_add_test(NAME test_scenarios SOURCES test_scenarios.cpp LIBS locopush_scenarios
  LABELS closed_loop)
set_tests_properties(test_scenarios PROPERTIES COST 7)  # seconds natively: start it early
# The cross build runs a subset of the outcomes under the emulator (about 20 s each there; all
# of them take 3 minutes): S1 and S2 with the hierarchical MPC, S2 being the one that once
# did not settle on aarch64 (docs/robot.md, "The robot's build and the host's").
if(CMAKE_CROSSCOMPILING)
  add_test(NAME test_scenarios_cross_subset COMMAND test_scenarios
           -sn HierarchicalMpcFollowsTheStraightLine -sn HierarchicalMpcTracksEverySpeedStepWithinASecond)
  set_tests_properties(test_scenarios_cross_subset PROPERTIES LABELS "unit;closed_loop" TIMEOUT 600)
  locopush_unit_test_needs(test_scenarios)
endif()

# The box's turning radius formula (firmware/control/push_limits.hpp) against the plant's box
# pushed at a constant offset.
locopush_add_test(NAME test_turn_radius SOURCES test_turn_radius.cpp LIBS locopush_plant locopush_control)
