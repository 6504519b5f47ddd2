# Cross build for the robot computer: 64-bit ARM (Jetson / Raspberry Pi class), Debian's
# g++-aarch64-linux-gnu. Tests run on the build host under qemu-aarch64 through
# CMAKE_CROSSCOMPILING_EMULATOR, so a plain `ctest` in the build tree runs them.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

# Sysroot of the cross toolchain first; multiarch arm64 libraries (CppUTest) next.
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu /usr/lib/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
# Eigen is header-only and architecture independent: its package config lives on the host.
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)

# pkg-config must see arm64's .pc files, not the host's.
set(ENV{PKG_CONFIG_LIBDIR} /usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig)
set(ENV{PKG_CONFIG_SYSROOT_DIR} "")
# CppUTest's headers are architecture independent and live in /usr/include. -idirafter
# searches there only after the cross sysroot, so the cross glibc headers always win.
set(CMAKE_CXX_FLAGS_INIT "-idirafter /usr/include")

set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64;-L;/usr/aarch64-linux-gnu)
