// Progress of long work: a one-line bar with rate and ETA on a TTY (stderr),
// plain periodic lines otherwise (logs, CI). Thread-compatible, not thread-safe.
#pragma once

#include <cstdint>
#include <string>

#include "colmap_ext/util/timer.h"

namespace salientgs {

class ProgressBar {
 public:
  // `label` names the work ("GMM", "training"); `total` units are expected.
  ProgressBar(std::string label, int64_t total, std::string unit = "it");
  ~ProgressBar();
  // Sets the number of finished units; `status` is free text shown after the bar.
  void Update(int64_t done, const std::string& status = "");
  void Finish(const std::string& status = "");

 private:
  void Print(bool final_line, const std::string& status);

  std::string label_;
  std::string unit_;
  int64_t total_;
  int64_t done_ = 0;
  bool tty_;
  bool finished_ = false;
  Timer timer_;
  double last_print_ = -1e9;
};

}  // namespace salientgs
