# The MuJoCo plant (docs/plant.md, "The MuJoCo plant"): host code only, on Debian's
# libmujoco-dev (CMake package "mujoco"). Nothing in firmware/, hal/ or mpc/ links it; the
# test mujoco_not_in_firmware checks that.
find_package(mujoco QUIET)
if(CMAKE_CROSSCOMPILING OR NOT mujoco_FOUND)
  message(STATUS "locopush: no MuJoCo plant in this build (libmujoco-dev not found or cross build)")
  return()
endif()

# Debian's package names /usr/include/libqhull_r/ among its include directories, which exists
# only with libqhull-dev (MuJoCo's public headers do not need it): keep the ones that exist.
get_target_property(_mujoco_includes mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
set(_mujoco_existing_includes)
foreach(_dir IN LISTS _mujoco_includes)
  if(EXISTS "${_dir}")
    list(APPEND _mujoco_existing_includes "${_dir}")
  endif()
endforeach()
set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_mujoco_existing_includes}")

add_library(locopush_mujoco_plant STATIC mujoco_plant.cpp mujoco_model.cpp)
target_link_libraries(locopush_mujoco_plant PUBLIC locopush_closed_loop PRIVATE mujoco::mujoco)
target_compile_options(locopush_mujoco_plant PRIVATE -Wall -Wextra -Wshadow -Wdouble-promotion)
target_compile_definitions(locopush_mujoco_plant PRIVATE
  LOCOPUSH_MUJOCO_DEFAULT_MODEL="${CMAKE_CURRENT_SOURCE_DIR}/a1.xml")

# mujoco_diag: one scenario with the MuJoCo plant's settings changed (docs/plant.md, why the
# two plants differ). A tool, not a test.
add_executable(mujoco_diag mujoco_diag.cpp $<TARGET_OBJECTS:locopush_alloc_counter_new>)
target_link_libraries(mujoco_diag PRIVATE locopush_scenarios)
locopush_host_tool(mujoco_diag)

# The plant's own tests and the two plants against each other (label closed_loop: host only).
locopush_add_test(NAME test_mujoco_plant SOURCES test_mujoco_plant.cpp
  LIBS locopush_mujoco_plant mujoco::mujoco LABELS closed_loop)

# The unchanged firmware on the MuJoCo plant (stand-up, a sensor fault, S1).
# The box-estimate test (three S3 runs, about half the executable's 16 s) is its own CTest
# entry, so that the two halves run in parallel; COST starts both early on a clean build.
locopush_add_test(NAME test_mujoco_closed_loop SOURCES test_mujoco_closed_loop.cpp
  LIBS locopush_scenarios LABELS closed_loop
  ARGS -xn OnLegsWithMassTheBoxEstimateHelpsThePushItWasToldWrong)
add_test(NAME test_mujoco_box_estimate COMMAND test_mujoco_closed_loop
         -sn OnLegsWithMassTheBoxEstimateHelpsThePushItWasToldWrong)
set_tests_properties(test_mujoco_box_estimate PROPERTIES LABELS closed_loop COST 8)
set_tests_properties(test_mujoco_closed_loop PROPERTIES COST 9)

# No MuJoCo reachable from the firmware (sources, libraries, the robot program).
add_test(NAME mujoco_not_in_firmware
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_mujoco_isolation.sh ${PROJECT_SOURCE_DIR}
          $<TARGET_FILE:locopush_mujoco_plant> $<TARGET_FILE:locopush_robot>
          $<TARGET_FILE:locopush_firmware> $<TARGET_FILE:locopush_control> $<TARGET_FILE:locopush_estimation>
          $<TARGET_FILE:locopush_model> $<TARGET_FILE:locopush_mpc> $<TARGET_FILE:locopush_hal>
          $<TARGET_FILE:locopush_hal_sim>)
set_tests_properties(mujoco_not_in_firmware PROPERTIES LABELS "static;closed_loop")

# --plant mujoco --model FILE on the command line: refusal (exit 2, one line), a run, the plant in metrics.json.
add_test(NAME mujoco_model_cli
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_model_cli.sh $<TARGET_FILE:locopush_sim>
          ${CMAKE_CURRENT_SOURCE_DIR}/a1.xml ${CMAKE_CURRENT_BINARY_DIR}/model_cli)
set_tests_properties(mujoco_model_cli PROPERTIES LABELS "tool;closed_loop")

# Real-time factor of the MuJoCo plant, alone and in the closed loop (not a test).
add_executable(mujoco_bench mujoco_bench.cpp $<TARGET_OBJECTS:locopush_alloc_counter_new>)
target_link_libraries(mujoco_bench PRIVATE locopush_scenarios)
