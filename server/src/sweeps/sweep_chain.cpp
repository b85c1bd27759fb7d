// Chained sweeps: submitting a link when its predecessor completes (sweep_chain.hpp).
#include "sweeps/sweep_chain.hpp"

#include <nlohmann/json.hpp>

namespace lfdem::server {

int advance_chains(const JobService& jobs, store::JobStore& store, ControlBoard& board,
                   const std::function<void(const std::string&)>& log) {
  auto ready = store.ready_links();
  if (!ready.ok()) {
    log("chains: cannot read the waiting links: " + ready.status().to_string());
    return 0;
  }
  int moved = 0;
  for (const store::JobStore::WaitingLink& w : ready.value()) {
    const store::ChainLink& l = w.link;
    const std::string before = "point " + std::to_string(l.after.value_or(-1));
    auto stop = [&](const std::string& reason) {
      store::Status s = store.stop_link(w.sweep_id, l.index, reason);
      if (s.ok()) ++moved;
      else if (s.code() != store::ErrorCode::kConflict)
        log("chains: cannot stop point " + std::to_string(l.index) + " of sweep " + w.sweep_id +
            ": " + s.to_string());
    };
    if (!w.parent_job) {
      stop("the chain stopped before this point: " + before + " " +
           w.parent_reason.value_or("stopped"));
      continue;
    }
    auto parent = store.get(*w.parent_job);
    if (!parent.ok()) {
      log("chains: cannot read job " + *w.parent_job + ": " + parent.status().to_string());
      continue;
    }
    const store::JobState st = parent->state;
    if (st == store::JobState::kFailed || st == store::JobState::kCancelled) {
      std::string why = before + " (job " + *w.parent_job + ") " + store::job_state_name(st);
      if (parent->error) why += ": " + *parent->error;
      stop("its predecessor " + why);
      continue;
    }
    if (st != store::JobState::kCompleted) continue;  // queued, running or paused: wait
    nlohmann::json spec = nlohmann::json::parse(l.job_spec, nullptr, false);
    if (!spec.is_object()) {
      stop("its stored spec is not a JSON object");
      continue;
    }
    spec["configuration"] = {{"from_job", *w.parent_job}};
    auto sub = jobs.prepare_submission(spec);
    if (!sub.ok()) {
      stop("cannot start from " + before + " (job " + *w.parent_job + "): " + sub.problem().detail);
      continue;
    }
    auto made = store.submit_link(w.sweep_id, l.index, sub->spec_text, sub->target_strain);
    if (made.ok()) {
      ++moved;
      board.notify_work();
    } else if (made.status().code() != store::ErrorCode::kConflict) {
      log("chains: cannot submit point " + std::to_string(l.index) + " of sweep " + w.sweep_id +
          ": " + made.status().to_string());
    }
  }
  return moved;
}

}  // namespace lfdem::server
