// lfdem run's progress line (progress_printer.hpp).
#include "progress_printer.hpp"

#include <cstdio>

namespace lfdem::cli {

ProgressPrinter::ProgressPrinter(std::function<LiveProgress()> live, double target)
    : live_(std::move(live)), target_(target) {}

void ProgressPrinter::post(double strain, double eta_r) {
  std::lock_guard<std::mutex> lock(m_);
  if (!started_) {
    const LiveProgress now = live_();
    start_steps_ = now.steps;
    start_strain_ = now.strain;
  }
  started_ = true;
  row_strain_ = strain;
  eta_r_ = eta_r;
  last_at_ = Clock::now();
}

void ProgressPrinter::finish() {
  {
    std::lock_guard<std::mutex> lock(m_);
    done_ = true;
  }
  cv_.notify_all();
}

void ProgressPrinter::report_until_done(std::chrono::milliseconds period) {
  std::unique_lock<std::mutex> lock(m_);
  while (!cv_.wait_for(lock, period, [this] { return done_; }))
    if (started_) print_locked();
}

void ProgressPrinter::print_final() {
  std::lock_guard<std::mutex> lock(m_);
  print_locked();
}

void ProgressPrinter::print_locked() const {
  const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
  const double at = std::chrono::duration<double>(last_at_ - start_).count();
  // Strain and steps are live (the engine publishes them every step); eta_r is the latest
  // row's, and its age is said when rows are far apart.
  const LiveProgress live = live_();
  char rate[32] = "-";
  if (elapsed > 0) std::snprintf(rate, sizeof rate, "%.1f", (live.steps - start_steps_) / elapsed);
  char age[48] = "";
  if (elapsed - at > 2.5) std::snprintf(age, sizeof age, "  (eta_r of strain %.6g)", row_strain_);
  // ETA at the pace so far; an "until" run may stop sooner (the target is its max_strain).
  char eta[32] = "ETA -";
  const double pace = elapsed > 0 ? (live.strain - start_strain_) / elapsed : 0;
  if (pace > 0 && live.strain <= target_) {
    const double left = (target_ - live.strain) / pace;
    if (left < 120) std::snprintf(eta, sizeof eta, "ETA %.0f s", left);
    else if (left < 7200) std::snprintf(eta, sizeof eta, "ETA %.1f min", left / 60);
    else std::snprintf(eta, sizeof eta, "ETA %.1f h", left / 3600);
  }
  std::fprintf(stderr, "strain %.6g / %.6g  eta_r %.6g  steps/s %s  elapsed %.1f s  %s%s\n",
               live.strain, target_, eta_r_, rate, elapsed, eta, age);
  std::fflush(stderr);
}

}  // namespace lfdem::cli
