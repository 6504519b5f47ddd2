# State estimation: trunk (IMU + delayed mocap), box (constant-velocity filter) and the box's
# mass and ground friction (windowed least squares on the push), the feet's ground forces from
# the legs' momentum.
add_library(locopush_estimation STATIC estimator.cpp box_params_estimator.cpp leg_force_observer.cpp)
target_include_directories(locopush_estimation PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(locopush_estimation PUBLIC locopush_model locopush_hal Eigen3::Eigen)
locopush_embedded_target(locopush_estimation)
