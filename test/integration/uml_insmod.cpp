// uml_insmod MODULE.ko...: loads kernel modules with finit_module(2), in order. The UML guest
// runs on the host's root file system, which need not have kmod's insmod installed.
#include <fcntl.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const int fd = ::open(argv[i], O_RDONLY | O_CLOEXEC);
    if (fd < 0 || (::syscall(SYS_finit_module, fd, "", 0) != 0 && errno != EEXIST)) {
      std::perror(argv[i]);
      return 1;
    }
    ::close(fd);
  }
  return 0;
}
