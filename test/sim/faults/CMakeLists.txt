# Faults end to end in closed loop (firmware + simulated HAL + plant): the mocap faults as a
# CppUTest suite, and fault_table, which measures every fault's detection time and reaction.
locopush_add_test(NAME test_closed_loop_faults SOURCES test_closed_loop_faults.cpp
  LIBS locopush_closed_loop LABELS "closed_loop;unit")

# fault_table: prints the table of docs/faults.md. The test checks each row against what SPEC
# section 5 asks (the expectations are in the script, written from SPEC, not from the output).
add_executable(fault_table fault_table.cpp)
target_link_libraries(fault_table PRIVATE locopush_closed_loop)
target_compile_options(fault_table PRIVATE -Wall -Wextra)
locopush_host_tool(fault_table)
# The binary runs through the cross build's emulator (qemu-aarch64) when there is one.
add_test(NAME fault_table
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_fault_table.sh ${CMAKE_CROSSCOMPILING_EMULATOR}
          $<TARGET_FILE:fault_table>)
set_tests_properties(fault_table PROPERTIES LABELS "tool;closed_loop")
