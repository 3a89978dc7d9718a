// tests/support/private_display.cpp — see private_display.h. POSIX and
// Linux (prctl) only, as the GUI tests are.
#include "tests/support/private_display.h"

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace trusmesh::testing {

bool private_display_wanted() {
  const char* v = std::getenv("TRUSMESH_TEST_XVFB");
  return v && std::strcmp(v, "1") == 0;
}

bool PrivateDisplay::start(std::string* error) {
  int fds[2];
  if (pipe(fds) != 0) {
    *error = std::string("pipe: ") + std::strerror(errno);
    return false;
  }
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    *error = std::string("fork: ") + std::strerror(errno);
    close(fds[0]);
    close(fds[1]);
    return false;
  }
  if (pid == 0) {  // the server: dies with the test process
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);
    close(fds[0]);
    const std::string fd = std::to_string(fds[1]);
    execlp("Xvfb", "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", "1920x1200x24", "-nolisten", "tcp", "-noreset",
           static_cast<char*>(nullptr));
    _exit(127);
  }
  close(fds[1]);
  pid_ = pid;
  // The server writes its display number and a newline once it accepts
  // connections; EOF (it exited) or 20 s without an answer is a failure.
  std::string number;
  pollfd p{fds[0], POLLIN, 0};
  while (number.empty() || number.back() != '\n') {
    const int r = poll(&p, 1, 20000);
    char buf[32];
    const ssize_t n = r > 0 ? read(fds[0], buf, sizeof buf) : -1;
    if (r < 0 && errno == EINTR) continue;
    if (n <= 0) {
      close(fds[0]);
      *error = r == 0 ? "Xvfb did not answer within 20 s" : "Xvfb could not be started (is the xvfb package installed?)";
      return false;
    }
    number.append(buf, static_cast<size_t>(n));
  }
  close(fds[0]);
  number.pop_back();
  name_ = ":" + number;
  setenv("DISPLAY", name_.c_str(), 1);
  return true;
}

PrivateDisplay::~PrivateDisplay() {
  if (pid_ <= 0) return;
  kill(pid_, SIGTERM);
  int status = 0;
  while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
}

}  // namespace trusmesh::testing
