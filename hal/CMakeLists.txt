# The hardware abstraction layer: frame types, device interfaces and their backends.
# Standard library only; knows nothing of firmware/ or mpc/.
add_library(locopush_hal STATIC interfaces.cpp)
target_include_directories(locopush_hal PUBLIC ${PROJECT_SOURCE_DIR})
locopush_embedded_target(locopush_hal)
