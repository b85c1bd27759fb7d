// Requests from routes to the workers running jobs.
#include "lfdem/server/control_board.hpp"

#include <cstdint>

namespace lfdem::server {

void ControlBoard::register_job(const std::string& id, const std::string& worker) {
  std::lock_guard<std::mutex> lock(mu_);
  LiveJob j;
  j.worker = worker;
  jobs_[id] = j;
}

void ControlBoard::unregister_job(const std::string& id) {
  std::lock_guard<std::mutex> lock(mu_);
  jobs_.erase(id);
}

bool ControlBoard::request(const std::string& id, JobAction action) {
  std::lock_guard<std::mutex> lock(mu_);
  ++requests_;  // an executor running jobs elsewhere (Slurm) acts on it at once
  auto it = jobs_.find(id);
  if (it == jobs_.end()) return false;
  // A cancel overrides a pending pause, never the other way round.
  if (it->second.requested != JobAction::kCancel) it->second.requested = action;
  return true;
}

std::uint64_t ControlBoard::request_count() const {
  std::lock_guard<std::mutex> lock(mu_);
  return requests_;
}

JobAction ControlBoard::requested(const std::string& id) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = jobs_.find(id);
  return it == jobs_.end() ? JobAction::kNone : it->second.requested;
}

void ControlBoard::set_rates(const std::string& id, double steps_per_second,
                             double strain_per_second) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = jobs_.find(id);
  if (it == jobs_.end()) return;
  it->second.steps_per_second = steps_per_second;
  it->second.strain_per_second = strain_per_second;
}

bool ControlBoard::live(const std::string& id, LiveJob& out) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = jobs_.find(id);
  if (it == jobs_.end()) return false;
  out = it->second;
  return true;
}

double ControlBoard::total_steps_per_second() const {
  std::lock_guard<std::mutex> lock(mu_);
  double s = 0;
  for (const auto& kv : jobs_) s += kv.second.steps_per_second;
  return s;
}

int ControlBoard::running_count() const {
  std::lock_guard<std::mutex> lock(mu_);
  return static_cast<int>(jobs_.size());
}

void ControlBoard::stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
}

bool ControlBoard::stopping() const {
  std::lock_guard<std::mutex> lock(mu_);
  return stopping_;
}

void ControlBoard::notify_work() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    ++work_generation_;
  }
  cv_.notify_all();
}

void ControlBoard::wait_for_work(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mu_);
  const std::uint64_t seen = work_generation_;
  cv_.wait_for(lock, timeout, [&] { return stopping_ || work_generation_ != seen; });
}

void ControlBoard::wait_for_stop(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait_for(lock, timeout, [&] { return stopping_; });
}

}  // namespace lfdem::server
