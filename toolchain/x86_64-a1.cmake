# Build for the Unitree A1's own x86-64 board: an Atom-class CPU without AVX. Targets the
# x86-64-v2 level (SSE4.2, POPCNT); never -march=native, so a binary built on a desktop runs
# on the robot. The build host is x86-64 too, so the tests run natively (v2 is a subset of
# any machine that builds this).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR x86_64)
set(CMAKE_C_COMPILER gcc)
set(CMAKE_CXX_COMPILER g++)
set(CMAKE_C_FLAGS_INIT "-march=x86-64-v2 -mtune=generic")
set(CMAKE_CXX_FLAGS_INIT "-march=x86-64-v2 -mtune=generic")
