#include "colmap_ext/util/subprocess.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <iterator>
#include <filesystem>
#include <fstream>

#include "colmap_ext/util/logging.h"
#include "colmap_ext/util/string.h"

namespace salientgs {

std::string SubprocessResult::Tail(int num_lines) const {
  if (log_path.empty()) return "";
  std::ifstream f(log_path);
  std::deque<std::string> lines;
  std::string line;
  while (std::getline(f, line)) {
    lines.push_back(line);
    if (static_cast<int>(lines.size()) > num_lines) lines.pop_front();
  }
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

namespace {

constexpr int kForwardedSignals[] = {SIGINT, SIGTERM, SIGHUP};
volatile sig_atomic_t g_child_pid = 0;
volatile sig_atomic_t g_interrupt_signal = 0;

void ForwardToChild(int sig) {
  g_interrupt_signal = sig;
  if (g_child_pid > 0) kill(static_cast<pid_t>(g_child_pid), sig);
}

// Forwards the interrupting signals to the child for its lifetime (RAII).
class SignalForwarding {
 public:
  SignalForwarding() {
    struct sigaction action = {};
    action.sa_handler = ForwardToChild;
    sigemptyset(&action.sa_mask);
    for (size_t i = 0; i < std::size(kForwardedSignals); ++i) sigaction(kForwardedSignals[i], &action, &previous_[i]);
  }
  ~SignalForwarding() {
    g_child_pid = 0;
    for (size_t i = 0; i < std::size(kForwardedSignals); ++i) sigaction(kForwardedSignals[i], &previous_[i], nullptr);
  }
  void SetChild(pid_t pid) {
    g_child_pid = pid;
    if (g_interrupt_signal != 0) kill(pid, g_interrupt_signal);  // arrived between fork and here
  }

 private:
  struct sigaction previous_[std::size(kForwardedSignals)];
};

}  // namespace

int InterruptSignal() { return g_interrupt_signal; }

static std::vector<char*> ToCharVector(const std::vector<std::string>& argv) {
  std::vector<char*> out;
  for (const auto& a : argv) out.push_back(const_cast<char*>(a.c_str()));
  out.push_back(nullptr);
  return out;
}

SubprocessResult RunSubprocess(const std::vector<std::string>& argv, const SubprocessOptions& options) {
  THROW_CHECK(!argv.empty());
  SubprocessResult result;
  result.log_path = options.log_path;
  int pipe_fd[2] = {-1, -1};
  int log_fd = -1;
  if (!options.log_path.empty()) {
    log_fd = open(options.log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (log_fd < 0) THROW_ERROR("Cannot write log file " << options.log_path << ": " << std::strerror(errno));
    if (options.echo && pipe2(pipe_fd, O_CLOEXEC) != 0) THROW_ERROR("pipe() failed: " << std::strerror(errno));
  }
  // Probe that the program can be started before forking, for a clear error.
  int exec_err_pipe[2];
  if (pipe2(exec_err_pipe, O_CLOEXEC) != 0) THROW_ERROR("pipe() failed: " << std::strerror(errno));
  SignalForwarding forwarding;
  const pid_t pid = fork();
  if (pid < 0) THROW_ERROR("fork() failed: " << std::strerror(errno));
  if (pid == 0) {
    close(exec_err_pipe[0]);
    if (log_fd >= 0) {
      const int out_fd = options.echo ? pipe_fd[1] : log_fd;
      dup2(out_fd, 1);
      dup2(out_fd, 2);
    }
    for (const auto& [key, value] : options.env) setenv(key.c_str(), value.c_str(), 1);
    std::vector<char*> cargv = ToCharVector(argv);
    execvp(cargv[0], cargv.data());
    const int err = errno;
    if (write(exec_err_pipe[1], &err, sizeof(err)) < 0) {
    }
    _exit(127);
  }
  close(exec_err_pipe[1]);
  forwarding.SetChild(pid);
  if (options.echo && log_fd >= 0) {
    close(pipe_fd[1]);
    char buf[4096];
    ssize_t n;
    while ((n = read(pipe_fd[0], buf, sizeof(buf))) > 0 || (n < 0 && errno == EINTR)) {
      if (n > 0 && (write(log_fd, buf, n) < 0 || write(2, buf, n) < 0)) {
      }
    }
    close(pipe_fd[0]);
  }
  int exec_errno = 0;
  ssize_t got;
  while ((got = read(exec_err_pipe[0], &exec_errno, sizeof(exec_errno))) < 0 && errno == EINTR) {
  }
  const bool exec_failed = got == sizeof(exec_errno);
  close(exec_err_pipe[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (log_fd >= 0) close(log_fd);
  if (exec_failed) THROW_ERROR("Cannot run " << argv[0] << ": " << std::strerror(exec_errno));
  if (WIFEXITED(status)) {
    result.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    result.exit_code = 128 + WTERMSIG(status);
  }
  if (g_interrupt_signal != 0) {
    THROW_ERROR("interrupted by signal " << g_interrupt_signal << " (" << strsignal(g_interrupt_signal)
                                         << ") while " << argv[0] << " ran; it was stopped too");
  }
  return result;
}

void ExecProgram(const std::vector<std::string>& argv) {
  THROW_CHECK(!argv.empty());
  std::vector<char*> cargv = ToCharVector(argv);
  execv(cargv[0], cargv.data());
  THROW_ERROR("Cannot run " << argv[0] << ": " << std::strerror(errno));
}

std::string CurrentExecutablePath() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? "" : p.string();
}

std::vector<std::string> FindOnPath(const std::string& name) {
  std::vector<std::string> found;
  const char* path_env = std::getenv("PATH");
  if (!path_env) return found;
  for (const auto& dir : Split(path_env, ":", /*skip_empty=*/true)) {
    const std::filesystem::path candidate = std::filesystem::path(dir) / name;
    if (access(candidate.c_str(), X_OK) != 0) continue;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(candidate, ec)) continue;
    const auto canonical = std::filesystem::canonical(candidate, ec);
    found.push_back(ec ? candidate.string() : canonical.string());
  }
  return found;
}

}  // namespace salientgs
