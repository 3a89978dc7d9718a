// tests/support/private_display.h — an X server of this test process's own,
// so that GUI test programs can run in parallel (ctest -j) without sharing
// one display: on a shared one, the window that another process maps takes
// the X input focus, the studio's window stops being the active one and its
// shortcuts stop matching. Started only when the environment asks for it
// (TRUSMESH_TEST_XVFB=1; scripts/test.sh does); otherwise the display the
// process was given (xvfb-run, a desktop) is used as before.
#pragma once

#include <string>
#include <sys/types.h>

namespace trusmesh::testing {

class PrivateDisplay {
 public:
  PrivateDisplay() = default;
  ~PrivateDisplay();
  PrivateDisplay(const PrivateDisplay&) = delete;
  PrivateDisplay& operator=(const PrivateDisplay&) = delete;

  /// Starts `Xvfb -displayfd` (a free display number chosen by the server,
  /// so that parallel starts never collide) with one 1920x1200x24 screen
  /// and sets DISPLAY for this process and the programs it starts. The
  /// server dies with this process (also on a crash: PR_SET_PDEATHSIG).
  /// False, with a message in *error, if Xvfb cannot be started or does not
  /// answer within 20 s.
  bool start(std::string* error);

  /// The display, e.g. ":7" (empty before start()).
  const std::string& name() const { return name_; }

 private:
  pid_t pid_ = -1;
  std::string name_;
};

/// True if TRUSMESH_TEST_XVFB asks for a private display ("1").
bool private_display_wanted();

}  // namespace trusmesh::testing
