// The study API's logic, free of HTTP: a jamming study places its own points (issue 17, item
// 6). Its points are a sweep of its own (mode zip over configuration.generate.phi and
// control.stress), so the sweep routes, table and dashboard apply to them; the study adds the
// list of decisions that placed them and the two fits.
//
// Lifecycle. POST /v1/studies/jamming stores the study, its sweep and the first design
// (analysis::initial_study_design) in one transaction. After that the daemon's study pass
// (advance, a few times a second) looks at each running study: when no run is pending it asks
// analysis::next_study_decision what to do with the runs so far, appends the decision to the
// store, then carries it out (a new sweep point for add_phi and replica, POST .../extend's
// logic for extend) and records the job. A decision stored but not carried out (the daemon
// died between the two) is carried out on the next pass, idempotently; the next decision is
// only made once the last one has its job, and the store refuses a decision index twice. The
// planner is a pure function of the runs, so the decisions are the runs' and not the clock's.
// "stop" closes the study as stopped "target" or "budget" once none of its runs is pending
// (a run the budget caught still ends and enters the fits); a decision that cannot be carried
// out (its spec refused) closes it as failed with the reason.
//
// Runs: each sweep point whose control.stress is one of the study's two imposed stresses; a
// queued, running or paused job is pending; failed or cancelled, or completed without a
// steady eta_r mean and standard error, counts as jammed. core_hours = the jobs' wall seconds
// / 3600, summed over the sweep's distinct jobs.
//
// Holds references to the job service, the store and the control board (thread-safe) and no
// state of its own: THREAD-SAFE, though one thread (the daemon's) should call advance.
#pragma once

#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "lfdem/server/control_board.hpp"
#include "lfdem/server/job_service.hpp"
#include "lfdem/server/problem.hpp"
#include "lfdem/store/job_store.hpp"

namespace lfdem::server {

class StudyService {
 public:
  StudyService(JobService& jobs, store::JobStore& store, ControlBoard& board);

  // POST /v1/studies/jamming: the study document (see get), or a 400 naming the field.
  Outcome<nlohmann::json> submit_jamming(const nlohmann::json& body);
  // GET /v1/studies/{id}: {"id", "kind", "name", "state": "running" | "stopped" | "failed" | "cancelled",
  // "stopped": null | "target" | "budget", "reason", "core_hours", "budget_core_hours",
  // "target_error", "decisions": [{"index", "action", "job_id", "reason", "regime", "phi",
  // "stress", "strain", "replica", "point", "predicted_core_hours", "predicted_error",
  // "fits_before", "decided_at", "applied_at"}], "fits": {"frictionless", "frictional"} (each
  // the reply of POST /v1/analysis/jamming-fit on the sweep in the regime's stress window, or
  // null with the reason in "fit_problems"), "errors" (per regime the error it steers by:
  // analysis::study_error of that fit, or null), "sweep" (its id), "request", "created_at",
  // "updated_at", "links"}.
  Outcome<nlohmann::json> get(const std::string& id) const;
  // POST /v1/studies/{id}/cancel: the study decides nothing more (state "cancelled") and every
  // queued, running or paused job of its sweep is cancelled (SweepService::act). 409 when the
  // study is not running. The reply: {"study", "sweep_action"} (the sweep action's reply).
  Outcome<nlohmann::json> cancel(const std::string& id);
  // GET /v1/studies: {"studies": [summaries: the document without decisions and fits]}.
  Outcome<nlohmann::json> list() const;
  // One pass over the running studies (see above). Returns how many changed; store errors are
  // logged and the study is left for the next pass.
  int advance(const std::function<void(const std::string&)>& log);

 private:
  nlohmann::json document(const store::Study& study, bool full) const;
  // One running study's step of advance (`changed` counts what it changed).
  void advance_study(const store::Study& study,
                     const std::function<Outcome<Submission>(const nlohmann::json&)>& check,
                     const std::function<void(const std::string&)>& log, int& changed);

  JobService& jobs_;
  store::JobStore& store_;
  ControlBoard& board_;
};

}  // namespace lfdem::server
