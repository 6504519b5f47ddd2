# Runs one command and checks its exit code and output (stdout and stderr together):
#   cmake -DCOMMAND="prog;arg;..." -DEXPECT_CODE=N -DEXPECT_OUTPUT=regex [-DFORBID_OUTPUT=regex]
#         -P expect_exit.cmake
execute_process(COMMAND ${COMMAND} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
set(all "${out}${err}")
if(NOT "${code}" STREQUAL "${EXPECT_CODE}")
  message(FATAL_ERROR "exit code ${code}, expected ${EXPECT_CODE}; output:\n${all}")
endif()
if(NOT all MATCHES "${EXPECT_OUTPUT}")
  message(FATAL_ERROR "output does not match '${EXPECT_OUTPUT}':\n${all}")
endif()
if(DEFINED FORBID_OUTPUT AND all MATCHES "${FORBID_OUTPUT}")
  message(FATAL_ERROR "output matches the forbidden '${FORBID_OUTPUT}':\n${all}")
endif()
message(STATUS "exit ${code} as expected; output:\n${all}")
