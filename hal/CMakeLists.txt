# The hardware abstraction layer: frame types, device interfaces and their backends.
# Standard library only; knows nothing of firmware/ or mpc/.
add_library(locopush_hal STATIC
  interfaces.cpp
  # CAN: pure codecs, then the SocketCAN backends (motor bus, IMU) and the traffic log
  can/can_frame.cpp
  can/motor_codec.cpp
  can/imu_codec.cpp
  can/can_log.cpp
  can/socketcan.cpp
  can/socketcan_bus.cpp
  can/socketcan_imu.cpp
  # motion capture: pure MAVLink parser, frame conversion and decoder, then the termios backend
  mocap/mavlink.cpp
  mocap/mocap_frames.cpp
  mocap/mocap_decoder.cpp
  mocap/serial_mocap.cpp
  # Linux clock
  linux/posix_clock.cpp)
target_include_directories(locopush_hal PUBLIC ${PROJECT_SOURCE_DIR})
locopush_embedded_target(locopush_hal)

# Simulated backends (mailboxes a simulation fills), a library of their own.
add_subdirectory(sim)
