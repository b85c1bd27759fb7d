// A fixed team of threads for the parallel parts of one simulation's step (the preconditioner's
// triangular solves and the sparse product; see engine/README.md, "Threads"). run(tasks, f)
// calls f(t) for every t in [0, tasks), task t on member t % size() (member 0 is the caller),
// and returns when all have finished. The work of a task never depends on which member runs it
// or on how many members there are, so the callers' results are the same for every team size.
//
// A step calls run() a few hundred times, often for tens of microseconds of work each, so the
// hand-over does not go through the kernel while it can be avoided: an idle member first
// watches the job counter for kSpinSeconds (spinning, with the CPU's pause hint), and only
// then sleeps on a condition variable; the caller waits for the members the same way. A member
// that sleeps is woken by the next run(). With one member (the default of a run) no thread is
// started and nothing spins.
//
// Owned by one simulation (no process-wide state); run() is called by one thread at a time.
#pragma once

#include <atomic>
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

  // How long a waiting member (or the caller) spins before it sleeps.
  static constexpr double kSpinSeconds = 200e-6;

 private:
  void member(int index);
  // Spins until done() holds or kSpinSeconds pass; true if done() holds.
  template <class Done>
  static bool spin(Done done);

  const int members_;  // fixed before the workers start (they read it)
  std::vector<std::thread> workers_;
  // The current job; written by run() before it publishes the generation, read by the members
  // after they see it.
  const std::function<void(int)>* job_ = nullptr;
  int tasks_ = 0;
  std::atomic<unsigned long> generation_{0};  // counts run() calls; a change starts the members
  std::atomic<int> pending_{0};               // members still busy with the current generation
  std::atomic<int> sleeping_{0};              // members asleep on start_
  std::atomic<bool> caller_sleeping_{false};  // run() asleep on done_
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::condition_variable start_, done_;
};

// Runs f(t) for every t in [0, tasks): on the team when there is one, else on the caller in
// order. The tasks are the same either way, so are the results.
template <class F>
void run_tasks(ThreadTeam* team, int tasks, F&& f) {
  if (team)
    team->run(tasks, f);
  else
    for (int t = 0; t < tasks; ++t) f(t);
}

}  // namespace lfdem::detail
