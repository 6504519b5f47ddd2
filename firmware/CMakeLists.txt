# Firmware: the A1 model, estimation, controllers and the loop. Uses mpc and hal; neither
# of those uses it.
add_subdirectory(model)
add_subdirectory(estimation)
add_subdirectory(control)
add_subdirectory(loop)
add_subdirectory(robot)
