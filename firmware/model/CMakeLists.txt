# The Unitree A1 model: parameters and per-leg kinematics.
add_library(locopush_model STATIC leg_kinematics.cpp)
target_include_directories(locopush_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(locopush_model PUBLIC Eigen3::Eigen)
locopush_embedded_target(locopush_model)
