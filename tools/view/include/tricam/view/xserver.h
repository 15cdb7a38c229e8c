// tricam-view — an X display for Debian's VTK, which renders only through X (GLX), even offscreen.
#pragma once

#include <memory>
#include <ostream>
#include <string>

#include <sys/types.h>

namespace tricam::view {

/** \brief A private Xvfb started when no usable display exists, killed when this object is destroyed (also
 * when an exception unwinds), on SIGINT/SIGTERM/SIGHUP, and — through PR_SET_PDEATHSIG — if the tool dies. */
class XServer {
 public:
  /** \brief Returns nullptr when $DISPLAY names a display that can be opened. Otherwise starts
   * `Xvfb -displayfd` (a free display number chosen by Xvfb), waits until it accepts connections (at most
   * `timeout_s`), sets $DISPLAY and returns the server. Throws std::runtime_error when Xvfb is not on PATH
   * ("install the xvfb package") or does not come up. Notes go to `log`. */
  static std::unique_ptr<XServer> ensureDisplay(std::ostream& log, double timeout_s = 20.0);

  ~XServer();
  XServer(const XServer&) = delete;
  XServer& operator=(const XServer&) = delete;
  const std::string& display() const { return display_; }
  pid_t pid() const { return pid_; }

  /// True when `display` (e.g. ":0") can be opened with Xlib.
  static bool canOpen(const std::string& display);

 private:
  XServer(pid_t pid, std::string display) : pid_(pid), display_(std::move(display)) {}
  pid_t pid_;
  std::string display_;
};

}  // namespace tricam::view
