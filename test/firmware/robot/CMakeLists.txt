# Tests of firmware/robot: the config parser, the runner and real-time preparation, the log's
# drain thread, the stop sequence in closed loop, the allocation guard, and the robot
# program's refusals.
locopush_add_test(NAME test_robot_config SOURCES test_robot_config.cpp LIBS locopush_robot_runtime)
locopush_add_test(NAME test_cyclic_runner SOURCES test_cyclic_runner.cpp LIBS locopush_robot_runtime)
locopush_add_test(NAME test_log_drain SOURCES test_log_drain.cpp LIBS locopush_robot_runtime)
# Figures only (rows/s and CAN frames/s the drain sustains), not a test.
add_executable(log_drain_bench log_drain_bench.cpp)
target_link_libraries(log_drain_bench PRIVATE locopush_robot_runtime)
locopush_add_test(NAME test_robot_stop SOURCES test_robot_stop.cpp
  LIBS locopush_robot_runtime locopush_closed_loop LABELS "closed_loop;unit")

# The guard's wrap, linked as in locopush_robot (not a CppUTest program: the tests' own
# allocation counter wraps the same symbols).
add_executable(alloc_guard_probe alloc_guard_probe.cpp)
target_link_libraries(alloc_guard_probe PRIVATE locopush_alloc_guard)
target_compile_options(alloc_guard_probe PRIVATE -O0)
add_test(NAME alloc_guard_counts COMMAND alloc_guard_probe)
locopush_unit_test_needs(alloc_guard_probe)
set_tests_properties(alloc_guard_counts PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "armed: 5 allocations 4 frees; disarmed: 0 allocations")

# locopush_robot refusing to start: exit code and message, label "tool".
set(data ${CMAKE_CURRENT_SOURCE_DIR}/data)
function(robot_expect name code regex)
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND}
    "-DCOMMAND=${CMAKE_CROSSCOMPILING_EMULATOR};$<TARGET_FILE:locopush_robot>;${ARGN}"
    -DEXPECT_CODE=${code} "-DEXPECT_OUTPUT=${regex}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
  set_tests_properties(${name} PROPERTIES LABELS tool)
endfunction()
robot_expect(robot_needs_a_config 1 "--config FILE is required")
robot_expect(robot_rejects_unknown_arguments 1 "unexpected argument '--fast'" --fast)
robot_expect(robot_missing_config_file 2 "no_such.conf: cannot read the config: No such file"
  --config ${data}/no_such.conf --check)
robot_expect(robot_names_an_unknown_key_and_its_line 2 "bad_key.conf:5: unknown key \\(key 'box_mass'\\)"
  --config ${data}/bad_key.conf --check)
robot_expect(robot_names_a_bad_value_and_its_line 2 "bad_value.conf:2: expected strict or best_effort \\(key 'realtime'\\)"
  --config ${data}/bad_value.conf --check)
robot_expect(robot_missing_path_file 2 "no_such_path.csv: cannot read the path file"
  --config ${data}/missing_path.conf --check)
robot_expect(robot_names_the_bad_line_of_the_path 2 "bad_path.csv:3: "
  --config ${data}/bad_path.conf --check)
robot_expect(robot_refuses_a_box_the_firmware_cannot_push 2
  "bad_box.conf:3: box too narrow.*key 'box_width_m'.*0.1 m, limit 0.12 m"
  --config ${data}/bad_box.conf --check)
robot_expect(robot_refuses_a_box_too_heavy_to_push 2
  "heavy_box.conf:3: box too heavy.*key 'box_mass_kg'.*106 N, limit 60 N"
  --config ${data}/heavy_box.conf --check)
robot_expect(robot_names_the_line_of_a_reversal_in_the_path 2
  "reversal.csv:4: path refused for this box: corner turns by more than the limit.*\\(180, limit 90\\)"
  --config ${data}/reversal.conf --check)
# Every missing device is named (the buses, the IMU bus and the tty), then it refuses.
robot_expect(robot_check_names_every_missing_device 3
  "CAN bus 'lpnocan0' \\(leg FR\\).*'lpnocan3' \\(leg RL\\).*'lpnocan4' \\(IMU\\).*'/nonexistent/locopush-tty'.*refusing to start: devices missing"
  --config ${data}/no_devices.conf --check)
# Without --check it refuses the same way, before touching real-time settings or motors.
add_test(NAME robot_will_not_run_without_devices COMMAND ${CMAKE_COMMAND}
  "-DCOMMAND=${CMAKE_CROSSCOMPILING_EMULATOR};$<TARGET_FILE:locopush_robot>;--config;${data}/no_devices.conf"
  -DEXPECT_CODE=3 "-DEXPECT_OUTPUT=refusing to start: devices missing" "-DFORBID_OUTPUT=realtime \\("
  -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake)
set_tests_properties(robot_will_not_run_without_devices PROPERTIES LABELS tool)

# locopush_robot on vcan inside a user-mode Linux guest: --check passes, a 1 s run and a
# SIGINT-stopped run end in Damping with motor replies over SocketCAN (label "integration").
if(NOT CMAKE_CROSSCOMPILING)  # the guest runs host binaries (test/integration builds the emulator)
  add_test(NAME uml_robot
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/uml/run_uml_robot.sh $<TARGET_FILE:locopush_robot>
            $<TARGET_FILE:can_motor_emulator> $<TARGET_FILE:uml_insmod> ${data}/straight.csv)
  set_tests_properties(uml_robot PROPERTIES LABELS integration TIMEOUT 240 SKIP_RETURN_CODE 77
    COST 8)
endif()
