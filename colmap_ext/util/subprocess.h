// Runs an external program with argv untouched, its stdout and stderr captured
// into a log file (and optionally echoed), and reports the exit status.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace salientgs {

struct SubprocessResult {
  int exit_code = -1;       // exit status, or 128 + signal number when killed
  std::string log_path;     // combined stdout+stderr, empty when not captured
  // The last lines of the log, for error messages.
  std::string Tail(int num_lines = 20) const;
};

struct SubprocessOptions {
  // Captured output goes here; empty = inherit the parent's stdout/stderr.
  std::string log_path;
  // Also copy captured output to our stderr as it arrives.
  bool echo = false;
  // Extra environment variables set for the child.
  std::map<std::string, std::string> env;
};

// Runs argv[0] (searched on PATH when it has no '/'). Never throws for a
// failing child; throws salientgs::Error when the program cannot be started.
// SIGINT, SIGTERM and SIGHUP sent to us while the child runs are forwarded to
// it; once it has exited, RunSubprocess throws salientgs::Error (so callers
// clean up on the way out) and InterruptSignal() tells the command which signal.
SubprocessResult RunSubprocess(const std::vector<std::string>& argv,
                               const SubprocessOptions& options = {});

// The interrupting signal seen while a child ran (0: none).
int InterruptSignal();

// Replaces the current process image (execv). Only returns by throwing.
[[noreturn]] void ExecProgram(const std::vector<std::string>& argv);

// Absolute path of the running executable (/proc/self/exe).
std::string CurrentExecutablePath();
// Every executable named `name` on PATH, in PATH order, as canonical paths.
std::vector<std::string> FindOnPath(const std::string& name);

}  // namespace salientgs
