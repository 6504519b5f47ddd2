# Integration tests against real kernel interfaces that this machine's kernel lacks, run in a
# user-mode Linux guest (Debian's user-mode-linux package). Label "integration".
add_executable(uml_insmod uml_insmod.cpp)
add_executable(can_motor_emulator can_motor_emulator.cpp)
target_link_libraries(can_motor_emulator PRIVATE locopush_can_emulator)
add_executable(can_integration_test can_integration_test.cpp)
target_link_libraries(can_integration_test PRIVATE locopush_hal)
foreach(t uml_insmod can_motor_emulator can_integration_test)
  target_compile_options(${t} PRIVATE -Wall -Wextra -Werror)
endforeach()
locopush_host_tool(uml_insmod can_motor_emulator can_integration_test)

# The guest runs host binaries: only a native build can do that.
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME uml_socketcan
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_uml_can.sh ${CMAKE_CURRENT_BINARY_DIR}
            $<TARGET_FILE:can_replay>)
  # COST: the longest tests start first on a clean build, which has no CTest timing data yet
  # (20 s here, most of it waiting for the guest).
  set_tests_properties(uml_socketcan PROPERTIES LABELS integration TIMEOUT 240
    SKIP_RETURN_CODE 77 COST 20)
endif()
