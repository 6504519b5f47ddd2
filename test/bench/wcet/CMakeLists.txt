# The WCET report (host tool, see docs/wcet.md):
#   wcet_report [--cycles N] --out DIR [--quick] [--no-callgrind] [--emulated] [--qemu CMD]
#               [--ftz-compare] [--no-ftz] [--robot-ipus R] [--robot-name TEXT]
# It reads the firmware's call graphs (*.ci) under this build tree, runs `size` on the firmware
# libraries and plots with plot_wcet.py, copied next to it in ${CMAKE_BINARY_DIR}/bin.
if(NOT TARGET locopush_closed_loop)
  return()
endif()

set(wcet_libraries locopush_model locopush_estimation locopush_control locopush_firmware locopush_mpc
    locopush_hal)
set(wcet_library_files)
foreach(lib ${wcet_libraries})
  list(APPEND wcet_library_files "${lib}=$<TARGET_FILE:${lib}>")
endforeach()
string(JOIN "," wcet_library_list ${wcet_library_files})

# `size` of the same toolchain as the objects (aarch64-linux-gnu-size in the cross build).
if(CMAKE_OBJDUMP)
  string(REGEX REPLACE "objdump$" "size" wcet_size_tool "${CMAKE_OBJDUMP}")
else()
  set(wcet_size_tool size)
endif()

add_executable(wcet_report wcet_report.cpp)
target_link_libraries(wcet_report PRIVATE locopush_closed_loop)
target_compile_options(wcet_report PRIVATE -Wall -Wextra -Werror)
target_compile_definitions(wcet_report PRIVATE
  LOCOPUSH_WCET_BUILD_DIR="${CMAKE_BINARY_DIR}"
  LOCOPUSH_WCET_LIBRARIES="${wcet_library_list}"
  LOCOPUSH_WCET_SIZE_TOOL="${wcet_size_tool}"
  LOCOPUSH_WCET_TARGET="${CMAKE_SYSTEM_PROCESSOR}$<$<BOOL:${CMAKE_CROSSCOMPILING}>: cross>")
set_target_properties(wcet_report PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# The task libraries first: the report reads their call graphs and sizes.
add_dependencies(wcet_report ${wcet_libraries})
# Its own code is bookkeeping and statistics; the firmware it times is built in the task
# libraries (explicit instantiations) at the project's level.
locopush_host_tool(wcet_report)
configure_file(plot_wcet.py ${CMAKE_BINARY_DIR}/bin/plot_wcet.py COPYONLY)

locopush_add_test(NAME test_wcet_evt SOURCES test_evt.cpp LABELS unit)
target_include_directories(test_wcet_evt PRIVATE ${PROJECT_SOURCE_DIR})
locopush_add_test(NAME test_wcet_qemu_trace SOURCES test_qemu_trace.cpp LABELS unit)
target_include_directories(test_wcet_qemu_trace PRIVATE ${PROJECT_SOURCE_DIR})

# The report's numbers are consistent (host only: the quick run with its pass without
# flush-to-zero and the callgrind driver takes ~30 s).
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME wcet_report_consistency
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_wcet_report.py --ftz-compare
            $<TARGET_FILE:wcet_report> ${CMAKE_CURRENT_BINARY_DIR}/consistency)
  set_tests_properties(wcet_report_consistency PROPERTIES LABELS tool TIMEOUT 300 COST 8)
endif()
# In the cross build the same check runs the aarch64 tool under qemu (a shorter run: emulated,
# the timings are only labelled, not meaningful; the structure and sums must still hold). The
# check hands the emulator to the tool (LOCOPUSH_WCET_QEMU) for its instruction counts, which it
# takes from a second qemu's execution trace.
if(CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR)
  find_program(LOCOPUSH_HOST_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
  string(JOIN ";" wcet_emulator ${CMAKE_CROSSCOMPILING_EMULATOR})
  add_test(NAME wcet_report_consistency_emulated
    COMMAND ${LOCOPUSH_HOST_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_wcet_report.py
            --emulator "${wcet_emulator}" --cycles 6000
            $<TARGET_FILE:wcet_report> ${CMAKE_CURRENT_BINARY_DIR}/consistency_emulated)
  set_tests_properties(wcet_report_consistency_emulated PROPERTIES LABELS "unit;tool" TIMEOUT 900)
  locopush_unit_test_needs(wcet_report)
endif()
