# libFuzzer targets (clang, ASan + UBSan): the MAVLink parser, the CAN codecs, can_replay's
# candump log parser. Built two ways:
#   * on its own, as run_fuzz.sh does:  CC=clang CXX=clang++ cmake -S test/fuzz -B build/fuzz
#   * from the top-level CMakeLists.txt when LOCOPUSH_FUZZ is ON (with clang).
# The code under test is compiled here from its sources, with coverage instrumentation.
cmake_minimum_required(VERSION 3.25)
if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  project(locopush_fuzz LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  get_filename_component(LOCOPUSH_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
else()
  set(LOCOPUSH_ROOT ${PROJECT_SOURCE_DIR})
endif()

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "test/fuzz needs clang (libFuzzer); skipped with ${CMAKE_CXX_COMPILER_ID}")
  return()
endif()

set(fuzz_flags -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
               -fno-omit-frame-pointer -g)
set(code_under_test
  ${LOCOPUSH_ROOT}/hal/can/can_frame.cpp
  ${LOCOPUSH_ROOT}/hal/can/motor_codec.cpp
  ${LOCOPUSH_ROOT}/hal/can/imu_codec.cpp
  ${LOCOPUSH_ROOT}/hal/can/can_log.cpp
  ${LOCOPUSH_ROOT}/hal/mocap/mavlink.cpp
  ${LOCOPUSH_ROOT}/test/tools/hal/candump_log.cpp)

add_library(locopush_fuzz_code STATIC ${code_under_test})
target_include_directories(locopush_fuzz_code PUBLIC ${LOCOPUSH_ROOT} ${LOCOPUSH_ROOT}/test/tools/hal)
target_compile_options(locopush_fuzz_code PRIVATE ${fuzz_flags})

foreach(target fuzz_mavlink fuzz_can_codecs fuzz_candump)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE locopush_fuzz_code)
  target_compile_options(${target} PRIVATE ${fuzz_flags})
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()

# The seed corpus generator: plain code, no instrumentation.
add_executable(fuzz_seeds fuzz_seeds.cpp
  ${LOCOPUSH_ROOT}/hal/can/can_frame.cpp
  ${LOCOPUSH_ROOT}/hal/can/motor_codec.cpp
  ${LOCOPUSH_ROOT}/hal/can/imu_codec.cpp
  ${LOCOPUSH_ROOT}/hal/mocap/mavlink.cpp)
target_include_directories(fuzz_seeds PRIVATE ${LOCOPUSH_ROOT})
