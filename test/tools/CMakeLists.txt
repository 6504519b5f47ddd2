# Host tools used by the tests.

# The heap/dynamic-construct scanner, its unit tests, and its run over the firmware sources.
add_library(locopush_heap_scan STATIC heap_scan.cpp)
target_include_directories(locopush_heap_scan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
add_executable(heap_scan heap_scan_main.cpp)
target_link_libraries(heap_scan PRIVATE locopush_heap_scan)
locopush_host_tool(locopush_heap_scan heap_scan)

locopush_add_test(NAME test_heap_scan SOURCES test_heap_scan.cpp LIBS locopush_heap_scan)

# The rules hold in everything that runs on the robot, generated solvers included.
add_test(NAME heap_scan_firmware
  COMMAND heap_scan ${PROJECT_SOURCE_DIR}/firmware ${PROJECT_SOURCE_DIR}/hal
          ${PROJECT_SOURCE_DIR}/mpc ${LOCOPUSH_GENERATED_DIR})
set_tests_properties(heap_scan_firmware PROPERTIES LABELS "unit;static")
locopush_unit_test_needs(heap_scan)
# ...and the scan is shown to catch a planted offender.
add_test(NAME heap_scan_catches_planted_offender
  COMMAND heap_scan ${CMAKE_CURRENT_SOURCE_DIR}/planted)
# The planted file holds three offences (an allocating header, a std::vector, a new[]).
set_tests_properties(heap_scan_catches_planted_offender PROPERTIES
  PASS_REGULAR_EXPRESSION "heap_scan: 1 files, 3 findings" LABELS "unit;static")

# a1_stand: the A1 stand pose and its gravity torques (the main job until the closed loop exists).
add_executable(a1_stand a1_stand.cpp)
target_link_libraries(a1_stand PRIVATE locopush_model)
target_compile_options(a1_stand PRIVATE -Wall -Wextra -Werror)
locopush_host_tool(a1_stand)
add_test(NAME a1_stand COMMAND a1_stand)
set_tests_properties(a1_stand PROPERTIES LABELS tool)
add_subdirectory(hal)
