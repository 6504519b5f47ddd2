# The robot program: the firmware on the real backends under a real-time cyclic runner.
#   locopush_robot_runtime  config parser, real-time preparation, runner, reports, the log's
#                           CSV formatter and drain thread (also used by the dry run in
#                           test/sim/dryrun)
#   locopush_alloc_guard    link-time wrap of the heap functions (see alloc_guard.hpp)
#   locopush_robot          the executable
find_package(Threads REQUIRED)
add_library(locopush_robot_runtime STATIC
  robot_config.cpp realtime.cpp cyclic_runner.cpp report.cpp text_file.cpp log_csv.cpp log_drain.cpp)
target_include_directories(locopush_robot_runtime PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(locopush_robot_runtime PUBLIC locopush_firmware locopush_hal Threads::Threads)
locopush_embedded_target(locopush_robot_runtime)

add_library(locopush_alloc_guard STATIC alloc_guard.cpp)
target_include_directories(locopush_alloc_guard PUBLIC ${PROJECT_SOURCE_DIR})
locopush_embedded_target(locopush_alloc_guard)
# The guard's wrappers need the program's references redirected to them. C++'s global
# allocation and deallocation functions go by their mangled names (size_t = unsigned long).
target_link_options(locopush_alloc_guard INTERFACE
  "LINKER:--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=free"
  "LINKER:--wrap=posix_memalign,--wrap=aligned_alloc,--wrap=memalign"
  "LINKER:--wrap=_Znwm,--wrap=_Znam,--wrap=_ZnwmRKSt9nothrow_t,--wrap=_ZnamRKSt9nothrow_t"
  "LINKER:--wrap=_ZnwmSt11align_val_t,--wrap=_ZnamSt11align_val_t"
  "LINKER:--wrap=_ZdlPv,--wrap=_ZdaPv,--wrap=_ZdlPvm,--wrap=_ZdaPvm"
  "LINKER:--wrap=_ZdlPvSt11align_val_t,--wrap=_ZdaPvSt11align_val_t")

add_executable(locopush_robot robot_main.cpp)
target_link_libraries(locopush_robot PRIVATE locopush_robot_runtime locopush_alloc_guard)
locopush_embedded_target(locopush_robot)
