# HAL tests. The CAN backends run against emulated actuators over socketpairs, the serial
# backend against a pseudo-terminal: real kernel interfaces, no hardware.
find_package(Threads REQUIRED)

locopush_add_test(NAME test_hal_commands SOURCES test_commands.cpp LIBS locopush_hal)

# Test support shared with the UML integration test (its motor emulator process).
add_library(locopush_can_emulator STATIC can_emulator.cpp)
target_include_directories(locopush_can_emulator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(locopush_can_emulator PUBLIC locopush_hal)
target_compile_options(locopush_can_emulator PRIVATE -Wall -Wextra -Werror)
locopush_host_tool(locopush_can_emulator)

locopush_add_test(NAME test_hal_can_codecs
  SOURCES test_motor_codec.cpp test_imu_codec.cpp test_can_errors.cpp test_can_log.cpp
  LIBS locopush_hal Threads::Threads)

locopush_add_test(NAME test_hal_socketcan
  SOURCES test_socketcan_bus.cpp test_socketcan_imu.cpp
  LIBS locopush_can_emulator)

locopush_add_test(NAME test_hal_mavlink
  SOURCES test_mavlink.cpp test_mocap_frames.cpp
  LIBS locopush_hal)

locopush_add_test(NAME test_hal_serial_mocap
  SOURCES test_serial_mocap.cpp
  LIBS locopush_hal util)

locopush_add_test(NAME test_hal_posix_clock
  SOURCES test_posix_clock.cpp
  LIBS locopush_hal)

# The mocap link's faults through the pty, the stream spoiled by the simulation's injector
# (which has its own tests here).
locopush_add_test(NAME test_hal_serial_mocap_faults
  SOURCES test_serial_mocap_faults.cpp test_byte_faults.cpp
  LIBS locopush_hal locopush_hal_sim util)
