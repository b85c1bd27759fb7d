// status.json of `lfdem worker` (job_dir_host.hpp).
#include "job_dir_host.hpp"

#include <unistd.h>

#include <cstdlib>

#include "lfdem/store/worker_files.hpp"

namespace lfdem::cli {

void JobDirHost::status(const std::string& state, const std::string& reason) {
  store::WorkerStatus st;
  st.state = state;
  st.reason = reason;
  st.strain = last_.strain;
  st.target_strain = last_.target_strain;
  st.eta_r = last_.eta_r;
  st.wall_seconds = last_.wall_seconds;
  st.steps_per_second = last_.steps_per_second;
  st.rows = last_.rows;
  st.checkpoint = last_.checkpoint;
  const char* sid = std::getenv("SLURM_JOB_ID");
  st.slurm_job_id = sid ? sid : "";
  const char* restarts = std::getenv("SLURM_RESTART_COUNT");
  st.restart_count = restarts ? std::atoi(restarts) : 0;
  st.pid = static_cast<long>(getpid());
  char host[256] = "";
  gethostname(host, sizeof host - 1);
  st.host = host;
  if (store::Status s = store::write_worker_status(*env_, dir_, st); !s.ok()) log("status: " + s.to_string());
}

}  // namespace lfdem::cli
