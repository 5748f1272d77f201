// Runs the real COLMAP 3.8 binary as a subprocess, headless: SIFT extraction
// and matching get `use_gpu 0` unless the caller passes its own value. Output
// is captured to a log; a failure throws salientgs::Error with COLMAP's last lines.
#pragma once

#include <string>
#include <vector>

namespace salientgs {

// The real COLMAP: $SALIENTGS_COLMAP_EXE, else the first `colmap` on PATH that
// is not this product's front-end. Throws a clear error when there is none.
std::string FindRealColmapExecutable();

struct ColmapRunOptions {
  // Where COLMAP's combined output goes; empty = a file in the temp folder.
  std::string log_path;
  // Copy COLMAP's output to our stderr while it runs.
  bool echo = false;
  // Allow GPU SIFT (needs a display in Debian's build); default CPU.
  bool use_gpu = false;
};

// Throws salientgs::Error naming the first "--Section.option" of `args` that
// `colmap <command>` does not take (read from its -h listing), so a typo is
// reported before any work starts.
void CheckColmapOptions(const std::string& command, const std::vector<std::string>& args);

// Runs `colmap <command> <args...>`. Returns on exit code 0.
void RunColmapCommand(const std::string& command, std::vector<std::string> args,
                      const ColmapRunOptions& options = {});

}  // namespace salientgs
