// A fixed team of threads for the parallel parts of one simulation's step (the preconditioner's
// triangular solves and the sparse product; see engine/README.md, "Threads"). run(tasks, f)
// calls f(t) for every t in [0, tasks), task t on member t % size() (member 0 is the caller),
// and returns when all have finished. The work of a task never depends on which member runs it
// or on how many members there are, so the callers' results are the same for every team size.
//
// Owned by one simulation (no process-wide state); run() is called by one thread at a time.
#pragma once

#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace lfdem::detail {

class ThreadTeam {
 public:
  // threads >= 1 members; threads - 1 of them are started here and wait for work.
  explicit ThreadTeam(int threads);
  ~ThreadTeam();
  ThreadTeam(const ThreadTeam&) = delete;
  ThreadTeam& operator=(const ThreadTeam&) = delete;

  int size() const { return members_; }
  // f must not throw.
  void run(int tasks, const std::function<void(int)>& f);

 private:
  void member(int index);

  const int members_;  // fixed before the workers start (they read it)
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  const std::function<void(int)>* job_ = nullptr;
  int tasks_ = 0;
  unsigned long generation_ = 0;  // counts run() calls; a change wakes the workers
  int pending_ = 0;               // workers still busy with the current generation
  bool stop_ = false;
};

}  // namespace lfdem::detail
