// Process-wide counters for /metrics, owned by the Daemon and passed by reference to routes
// and workers (no globals). Every member is an atomic: THREAD-SAFE.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <string>

#include "lfdem/store/job_lifecycle.hpp"

namespace lfdem::server {

struct Counters {
  std::atomic<std::uint64_t> http_requests{0};
  std::atomic<std::uint64_t> http_errors{0};  // responses with status >= 500
  std::atomic<std::uint64_t> jobs_submitted{0};
  std::atomic<std::uint64_t> rows_written{0};
  std::atomic<std::uint64_t> checkpoints_written{0};
  std::atomic<std::uint64_t> checkpoints_skipped{0};  // failed validation on resume
  std::atomic<std::uint64_t> resumes{0};              // runs continued from a checkpoint
  std::atomic<std::uint64_t> slurm_squeue_calls{0};   // slurm executor: one per poll
  std::atomic<std::uint64_t> slurm_sbatch_calls{0};   // submissions tried (failed ones too)
  std::atomic<int> watchers{0};                       // open /events streams
  std::atomic<std::uint64_t> watchers_refused{0};
};

// Prometheus text exposition (version 0.0.4) of the counters and the given gauges. lfdem_jobs
// has one line per state of job_states.def, 0 for a state missing from by_state.
std::string render_metrics(const Counters& c,
                           const std::map<store::JobState, std::int64_t>& by_state,
                           double steps_per_second, int running_here, int workers);

}  // namespace lfdem::server
