# Simulated backends of the HAL interfaces (mailboxes a simulation fills).
add_library(locopush_hal_sim STATIC sim_backends.cpp)
target_link_libraries(locopush_hal_sim PUBLIC locopush_hal)
locopush_embedded_target(locopush_hal_sim)
