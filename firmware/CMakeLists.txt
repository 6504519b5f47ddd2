# Firmware: the A1 model, controllers and the loop. Uses mpc and hal; neither uses it.
add_subdirectory(model)
