# State estimation: trunk (IMU + delayed mocap) and box (constant-velocity filter).
add_library(locopush_estimation STATIC estimator.cpp)
target_include_directories(locopush_estimation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(locopush_estimation PUBLIC locopush_model locopush_hal Eigen3::Eigen)
locopush_embedded_target(locopush_estimation)
