// Finding the simulator's helper scripts and running child processes (plots, the runs of
// locopush_compare). Host code, POSIX.
#pragma once

#include <string>
#include <sys/types.h>
#include <vector>

namespace locopush::app {

/// The directory of the running executable ("" if unknown).
std::string executable_dir();

/// `name` next to the executable (CMake copies the scripts there), else in the source tree's
/// test/sim/app; "" if neither exists.
std::string find_script(const std::string& name, const char* argv0);

/// Starts `argv[0]` with the arguments (no shell); stdout and stderr go to `log_file` when
/// it is not empty. Returns the child's pid, or -1.
pid_t spawn(const std::vector<std::string>& argv, const std::string& log_file = "");
/// Waits for any child; returns its pid and sets `exit_code` (128 + signal when killed), -1
/// when there is none.
pid_t wait_any(int& exit_code);

/// Runs /usr/bin/python3 SCRIPT ARGS... and returns its exit code.
int run_python(const std::string& script, const std::vector<std::string>& args);

}  // namespace locopush::app
