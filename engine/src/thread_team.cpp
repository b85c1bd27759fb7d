#include "thread_team.hpp"

namespace lfdem::detail {

ThreadTeam::ThreadTeam(int threads) : members_(threads < 1 ? 1 : threads) {
  workers_.reserve(members_ - 1);
  for (int k = 1; k < members_; ++k) workers_.emplace_back([this, k] { member(k); });
}

ThreadTeam::~ThreadTeam() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  start_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void ThreadTeam::run(int tasks, const std::function<void(int)>& f) {
  const int members = members_;
  if (members == 1 || tasks <= 1) {
    for (int t = 0; t < tasks; ++t) f(t);
    return;
  }
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    job_ = &f;
    tasks_ = tasks;
    pending_ = static_cast<int>(workers_.size());
    ++generation_;
  }
  start_.notify_all();
  for (int t = 0; t < tasks; t += members) f(t);
  std::unique_lock<std::mutex> lock(mutex_);
  done_.wait(lock, [this] { return pending_ == 0; });
  job_ = nullptr;
}

void ThreadTeam::member(int index) {
  const int members = members_;
  unsigned long seen = 0;
  for (;;) {
    const std::function<void(int)>* job;
    int tasks;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      job = job_;
      tasks = tasks_;
    }
    for (int t = index; t < tasks; t += members) (*job)(t);
    bool last;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      last = --pending_ == 0;
    }
    if (last) done_.notify_one();
  }
}

}  // namespace lfdem::detail
