// `lfdem run`'s progress line on stderr, every period from a thread of its own (one output
// point can take longer than the period for large N): the live strain and steps of the engine
// and the latest row's eta_r, with the row's age when rows are far apart, and the time left to
// the target strain at the pace so far (ETA).
// post() from the run's thread, the rest from the reporter's: one mutex between them.
#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>

#include "lfdem/run_control.hpp"

namespace lfdem::cli {

class ProgressPrinter {
 public:
  ProgressPrinter(std::function<LiveProgress()> live, double target);
  void post(double strain, double eta_r);  // a new row
  void finish();
  // Prints one line every `period` until finish().
  void report_until_done(std::chrono::milliseconds period);
  void print_final();

 private:
  using Clock = std::chrono::steady_clock;
  void print_locked() const;

  std::function<LiveProgress()> live_;
  const double target_;
  const Clock::time_point start_ = Clock::now();
  std::mutex m_;
  std::condition_variable cv_;
  double row_strain_ = 0, eta_r_ = 0;
  bool started_ = false;
  std::uint64_t start_steps_ = 0;
  double start_strain_ = 0;
  Clock::time_point last_at_ = start_;
  bool done_ = false;
};

}  // namespace lfdem::cli
