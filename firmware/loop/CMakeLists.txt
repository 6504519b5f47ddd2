# The scheduled loop: schedule table, executive, supervisor, the MPC task, log ring.
add_library(locopush_firmware STATIC config.cpp supervisor.cpp supervisor_input.cpp push_monitor.cpp mpc_task.cpp box_learning.cpp firmware.cpp)
target_include_directories(locopush_firmware PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(locopush_firmware PUBLIC locopush_control locopush_estimation locopush_hal)
locopush_embedded_target(locopush_firmware)
