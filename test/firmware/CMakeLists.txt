# Tests of firmware/, mirroring its tree.
add_subdirectory(model)
add_subdirectory(estimation)
add_subdirectory(control)
add_subdirectory(loop)
add_subdirectory(robot)
