# Simulated backends of the HAL interfaces (mailboxes a simulation fills) and the byte-stream
# corruption injector of the simulated mocap link.
add_library(locopush_hal_sim STATIC sim_backends.cpp byte_faults.cpp)
target_link_libraries(locopush_hal_sim PUBLIC locopush_hal)
locopush_embedded_target(locopush_hal_sim)
