// Prometheus text format for /metrics.
#include "lfdem/server/metrics.hpp"

#include <sstream>

namespace lfdem::server {
namespace {

void family(std::ostringstream& o, const char* name, const char* type, const char* help) {
  o << "# HELP " << name << " " << help << "\n# TYPE " << name << " " << type << "\n";
}

}  // namespace

std::string render_metrics(const Counters& c,
                           const std::map<store::JobState, std::int64_t>& by_state,
                           double steps_per_second, int running_here, int workers) {
  std::ostringstream o;
  auto count = [&](store::JobState s) {
    auto it = by_state.find(s);
    return it == by_state.end() ? std::int64_t{0} : it->second;
  };
  family(o, "lfdem_jobs", "gauge", "Jobs in the store by state.");
  for (store::JobState s : store::all_job_states())
    o << "lfdem_jobs{state=\"" << store::job_state_name(s) << "\"} " << count(s) << "\n";
  // Waiting for a worker: the jobs a worker's claim takes (job_states.def).
  std::int64_t waiting = 0;
  for (const store::JobTransition& t : store::job_transitions())
    if (t.action == store::JobAction::kClaim) waiting += count(t.from);
  family(o, "lfdem_queue_length", "gauge", "Jobs waiting for a worker.");
  o << "lfdem_queue_length " << waiting << "\n";
  family(o, "lfdem_steps_per_second", "gauge",
         "Integration steps per second summed over the jobs running in this process.");
  o << "lfdem_steps_per_second " << steps_per_second << "\n";
  family(o, "lfdem_workers", "gauge", "Simulation worker threads.");
  o << "lfdem_workers " << workers << "\n";
  family(o, "lfdem_workers_busy", "gauge", "Worker threads running a job.");
  o << "lfdem_workers_busy " << running_here << "\n";
  family(o, "lfdem_sse_watchers", "gauge", "Open /events streams.");
  o << "lfdem_sse_watchers " << c.watchers.load() << "\n";

  struct Counter {
    const char* name;
    const char* help;
    std::uint64_t value;
  };
  const Counter counters[] = {
      {"lfdem_http_requests_total", "HTTP requests served.", c.http_requests.load()},
      {"lfdem_http_server_errors_total", "HTTP responses with status >= 500.",
       c.http_errors.load()},
      {"lfdem_jobs_submitted_total", "Jobs created by POST /v1/jobs.", c.jobs_submitted.load()},
      {"lfdem_rows_written_total", "Time-series rows appended.", c.rows_written.load()},
      {"lfdem_checkpoints_written_total", "Checkpoints committed.",
       c.checkpoints_written.load()},
      {"lfdem_checkpoints_skipped_total", "Checkpoints that failed validation on resume.",
       c.checkpoints_skipped.load()},
      {"lfdem_resumes_total", "Runs continued from a checkpoint.", c.resumes.load()},
      {"lfdem_slurm_squeue_calls_total", "squeue calls of the slurm executor.",
       c.slurm_squeue_calls.load()},
      {"lfdem_slurm_sbatch_calls_total", "sbatch calls of the slurm executor.",
       c.slurm_sbatch_calls.load()},
      {"lfdem_sse_refused_total", "/events requests refused for lack of a watcher slot.",
       c.watchers_refused.load()},
  };
  for (const auto& k : counters) {
    family(o, k.name, "counter", k.help);
    o << k.name << " " << k.value << "\n";
  }
  return o.str();
}

}  // namespace lfdem::server
