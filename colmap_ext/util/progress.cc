#include "colmap_ext/util/progress.h"

#include <unistd.h>

#include <cstdio>

#include "colmap_ext/util/string.h"

namespace salientgs {

ProgressBar::ProgressBar(std::string label, int64_t total, std::string unit)
    : label_(std::move(label)), unit_(std::move(unit)), total_(total), tty_(isatty(2) != 0) {}

ProgressBar::~ProgressBar() {
  if (!finished_ && tty_ && done_ > 0) std::fputc('\n', stderr);
}

void ProgressBar::Update(int64_t done, const std::string& status) {
  done_ = done;
  const double now = timer_.ElapsedSeconds();
  // TTY: redraw at most 10x per second. Logs: one line every 10 seconds.
  if (now - last_print_ < (tty_ ? 0.1 : 10.0)) return;
  last_print_ = now;
  Print(false, status);
}

void ProgressBar::Finish(const std::string& status) {
  if (finished_) return;
  done_ = total_ > 0 ? total_ : done_;
  Print(true, status);
  finished_ = true;
}

void ProgressBar::Print(bool final_line, const std::string& status) {
  const double elapsed = timer_.ElapsedSeconds();
  const double rate = elapsed > 0 ? done_ / elapsed : 0.0;
  const double eta = (rate > 0 && total_ > done_) ? (total_ - done_) / rate : 0.0;
  char bar[33] = {0};
  const int width = 30;
  const int filled = total_ > 0 ? static_cast<int>(width * double(done_) / double(total_)) : 0;
  for (int i = 0; i < width; ++i) bar[i] = i < filled ? '#' : '.';
  char line[512];
  // The last line reports the total time; the others the estimated time left.
  std::snprintf(line, sizeof(line), "%s [%s] %lld/%lld %.1f %s/s %s %s %s", label_.c_str(), bar,
                static_cast<long long>(done_), static_cast<long long>(total_), rate, unit_.c_str(),
                final_line ? "in" : "ETA", final_line ? FormatDuration(elapsed).c_str() : FormatDuration(eta).c_str(),
                status.c_str());
  if (tty_) {
    std::fprintf(stderr, "\r\033[K%s%s", line, final_line ? "\n" : "");
  } else {
    std::fprintf(stderr, "%s\n", line);
  }
  std::fflush(stderr);
}

}  // namespace salientgs
