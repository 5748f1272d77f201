// OpenMP's thread count for one scope: a command that takes --num_threads sets it and leaves
// the caller's count as it found it (also when it throws).
#pragma once

#include <omp.h>

namespace salientgs {

class ScopedOmpThreads {
 public:
  // threads <= 0 keeps the current count.
  explicit ScopedOmpThreads(int threads) : saved_(omp_get_max_threads()) {
    if (threads > 0) omp_set_num_threads(threads);
  }
  ~ScopedOmpThreads() { omp_set_num_threads(saved_); }
  ScopedOmpThreads(const ScopedOmpThreads&) = delete;
  ScopedOmpThreads& operator=(const ScopedOmpThreads&) = delete;

 private:
  int saved_;
};

}  // namespace salientgs
