#include <tricam/view/xserver.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

#include <fcntl.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <X11/Xlib.h>

namespace tricam::view {

namespace {

std::atomic<pid_t> g_server{0};  // the running Xvfb, for the signal handler

void onSignal(int sig) {
  const pid_t pid = g_server.load();
  if (pid > 0) kill(pid, SIGTERM);
  std::signal(sig, SIG_DFL);
  raise(sig);
}

/// Full path of `name` on $PATH, or "".
std::string findOnPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const std::size_t end = dirs.find(':', start);
    std::string dir = dirs.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (dir.empty()) dir = ".";
    const std::string candidate = dir + "/" + name;
    struct stat st;
    if (stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) && access(candidate.c_str(), X_OK) == 0)
      return candidate;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return "";
}

/// Reads the display number Xvfb writes to the -displayfd pipe ("N\n"), or returns "" on EOF / timeout.
std::string readDisplayNumber(int fd, double timeout_s) {
  std::string buf;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (buf.find('\n') == std::string::npos) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return "";
    pollfd p{fd, POLLIN, 0};
    const int r = poll(&p, 1, static_cast<int>(left.count()));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return "";
    char c[16];
    const ssize_t k = read(fd, c, sizeof c);
    if (k <= 0) return "";
    buf.append(c, static_cast<std::size_t>(k));
  }
  return buf.substr(0, buf.find('\n'));
}

}  // namespace

bool XServer::canOpen(const std::string& display) {
  Display* d = XOpenDisplay(display.c_str());  // returns null without printing when it cannot connect
  if (!d) return false;
  XCloseDisplay(d);
  return true;
}

std::unique_ptr<XServer> XServer::ensureDisplay(std::ostream& log, double timeout_s) {
  const char* current = std::getenv("DISPLAY");
  if (current && *current) {
    if (canOpen(current)) return nullptr;
    log << "tricam-view: cannot open DISPLAY=" << current << "; starting a private Xvfb instead\n";
  }
  const std::string xvfb = findOnPath("Xvfb");
  if (xvfb.empty())
    throw std::runtime_error("no X display: DISPLAY is not set and Xvfb is not on PATH (VTK renders only through "
                             "X; install the xvfb package, set DISPLAY, or use --view grid, which needs no X)");
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {  // child: Xvfb, dying with its parent
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);
    close(fds[0]);
    const int devnull = open("/dev/null", O_RDWR);
    if (devnull >= 0) {
      dup2(devnull, 0);
      dup2(devnull, 1);
      dup2(devnull, 2);
    }
    const std::string fd = std::to_string(fds[1]);
    execl(xvfb.c_str(), "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", "1280x1024x24", "-nolisten", "tcp",
          "-noreset", static_cast<char*>(nullptr));
    _exit(127);
  }
  close(fds[1]);
  g_server = pid;
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, onSignal);
  std::unique_ptr<XServer> server(new XServer(pid, ""));  // from here on, the destructor kills Xvfb
  const std::string number = readDisplayNumber(fds[0], timeout_s);
  close(fds[0]);
  if (number.empty()) {
    int status = 0;
    const bool exited = waitpid(pid, &status, WNOHANG) == pid;
    if (exited) server->pid_ = 0;
    throw std::runtime_error(exited ? xvfb + " exited with status " + std::to_string(WEXITSTATUS(status)) +
                                          " before it was ready"
                                    : xvfb + " did not report a display within " + std::to_string(timeout_s) + " s");
  }
  server->display_ = ":" + number;
  setenv("DISPLAY", server->display_.c_str(), 1);
  return server;
}

XServer::~XServer() {
  if (pid_ <= 0) return;
  kill(pid_, SIGTERM);
  int status = 0;
  for (int k = 0; k < 200; ++k) {  // up to 2 s, then SIGKILL
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      g_server = 0;
      return;
    }
    usleep(10000);
  }
  kill(pid_, SIGKILL);
  waitpid(pid_, &status, 0);
  g_server = 0;
}

}  // namespace tricam::view
