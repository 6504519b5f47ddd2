# HAL host tools: mocap_decode, can_replay, mocap_send (README and docs/hal.md), their parsers'
# tests and smoke tests on generated input.
add_library(locopush_hal_tools STATIC candump_log.cpp mocap_csv.cpp)
target_include_directories(locopush_hal_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(locopush_hal_tools PUBLIC locopush_hal)
target_compile_options(locopush_hal_tools PRIVATE -Wall -Wextra -Werror)

foreach(tool mocap_decode can_replay mocap_send)
  add_executable(${tool} ${tool}.cpp)
  target_link_libraries(${tool} PRIVATE locopush_hal_tools)
  target_compile_options(${tool} PRIVATE -Wall -Wextra -Werror)
endforeach()
locopush_host_tool(locopush_hal_tools mocap_decode can_replay mocap_send)

locopush_add_test(NAME test_hal_tool_parsers SOURCES test_hal_tool_parsers.cpp
  LIBS locopush_hal_tools)

# Cross builds run the tools through the emulator.
string(REPLACE ";" " " tool_emulator "${CMAKE_CROSSCOMPILING_EMULATOR}")
foreach(kind mocap can)
  add_test(NAME hal_tools_${kind}_smoke
    COMMAND ${CMAKE_COMMAND} -E env "LOCOPUSH_EMULATOR=${tool_emulator}"
            bash ${CMAKE_CURRENT_SOURCE_DIR}/smoke_test.sh ${kind} ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(hal_tools_${kind}_smoke PROPERTIES LABELS unit)
endforeach()
locopush_unit_test_needs(mocap_decode can_replay mocap_send)
