# The simulated plant (SPEC section 7): host-only, its own kinematics, no firmware code.
add_library(locopush_plant STATIC plant.cpp plant_legs.cpp plant_box.cpp plant_geometry.cpp)
target_include_directories(locopush_plant PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(locopush_plant PUBLIC Eigen3::Eigen)
target_compile_options(locopush_plant PRIVATE -Wall -Wextra -Wshadow -Wdouble-promotion)

locopush_add_test(NAME test_plant
  SOURCES test_plant.cpp test_plant_legs.cpp test_plant_box.cpp test_plant_geometry.cpp
  LIBS locopush_plant
  LABELS unit)

# Real-time factor of the plant alone (not a test): plant_bench [simulated seconds]
add_executable(plant_bench plant_bench.cpp)
target_link_libraries(plant_bench PRIVATE locopush_plant)

# The closed loop: firmware + simulated HAL + plant.
add_library(locopush_closed_loop STATIC closed_loop.cpp)
target_link_libraries(locopush_closed_loop PUBLIC locopush_plant locopush_firmware locopush_hal_sim)

add_executable(sim_probe sim_probe.cpp)
target_link_libraries(sim_probe PRIVATE locopush_closed_loop)
locopush_host_tool(sim_probe)

locopush_add_test(NAME test_closed_loop SOURCES test_closed_loop.cpp LIBS locopush_closed_loop
  LABELS "closed_loop;unit")

# The multibody plant on MuJoCo (host builds with libmujoco-dev only).
add_subdirectory(mujoco)

# Faults end to end in closed loop.
add_subdirectory(faults)
add_subdirectory(app)
add_subdirectory(dryrun)
