// Who runs the simulations of claimed jobs. The HTTP API, the queue (jobs.db) and the job
// files are the same whichever executor runs: routes change states in the store, and the
// executor carries them out.
//
//   local   worker threads of this process (WorkerPool, job_runner.cpp); the default
//   slurm   one Slurm batch job per claim, running `lfdem worker --job-dir DIR` on a compute
//           node; followed through the job directory and one squeue call per poll
//           (slurm_executor.cpp)
//
// An Executor is driven from one thread (the Daemon): start() once, then stop() once. It
// shares with its threads only thread-safe objects (RunnerContext).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "lfdem/server/options.hpp"
#include "lfdem/server/problem.hpp"
#include "lfdem/server/worker_pool.hpp"

namespace lfdem::server {

// The executor names, for --executor and the job document's "executor".
const std::vector<std::string>& executor_names();  // {"local", "slurm"}


class Executor {
 public:
  virtual ~Executor() = default;
  virtual const char* name() const = 0;
  // Recovers what a dead process left (local: requeue its running jobs; slurm: adopt the
  // Slurm jobs still pending or running) and starts. A problem is a one-line reason.
  virtual Done start() = 0;
  // Stops taking work. Local: running jobs checkpoint and go back to queued. Slurm: the Slurm
  // jobs keep running; a restarted daemon adopts them.
  virtual void stop() = 0;
  // How many jobs it runs now (for /healthz "running" and logs).
  virtual int capacity() const = 0;
};

std::unique_ptr<Executor> make_local_executor(RunnerContext ctx, int workers);
std::unique_ptr<Executor> make_slurm_executor(RunnerContext ctx, SlurmOptions options);

}  // namespace lfdem::server
