#include "test/sim/app/app_paths.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <climits>

namespace locopush::app {

namespace {

bool exists(const std::string& f) {
  struct stat st;
  return ::stat(f.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

}  // namespace

std::string executable_dir() {
  char buf[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return "";
  const std::string exe(buf, static_cast<std::size_t>(n));
  const std::size_t slash = exe.rfind('/');
  return slash == std::string::npos ? "" : exe.substr(0, slash);
}

std::string find_script(const std::string& name, const char* argv0) {
  std::vector<std::string> candidates;
  const std::string dir = executable_dir();
  if (!dir.empty()) candidates.push_back(dir + "/" + name);
  if (argv0 != nullptr) {
    const std::string a = argv0;
    const std::size_t slash = a.rfind('/');
    if (slash != std::string::npos) candidates.push_back(a.substr(0, slash) + "/" + name);
  }
#ifdef LOCOPUSH_APP_SOURCE_DIR
  candidates.push_back(std::string(LOCOPUSH_APP_SOURCE_DIR) + "/" + name);
#endif
  for (const std::string& c : candidates) {
    if (exists(c)) return c;
  }
  return "";
}

pid_t spawn(const std::vector<std::string>& argv, const std::string& log_file) {
  if (argv.empty()) return -1;
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid != 0) return pid;  // parent (or -1)
  if (!log_file.empty()) {
    const int fd = ::open(log_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::close(fd);
    }
  }
  ::execv(args[0], args.data());
  ::_exit(127);
}

pid_t wait_any(int& exit_code) {
  int status = 0;
  pid_t pid;
  do {
    pid = ::waitpid(-1, &status, 0);
  } while (pid < 0 && errno == EINTR);
  if (pid < 0) return -1;
  exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  return pid;
}

int run_python(const std::string& script, const std::vector<std::string>& args) {
  std::vector<std::string> argv = {"/usr/bin/python3", script};
  argv.insert(argv.end(), args.begin(), args.end());
  const pid_t pid = spawn(argv);
  if (pid < 0) return -1;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

}  // namespace locopush::app
