// The job lifecycle: states, actions and transitions, all derived from job_states.def (the one
// table; read it first). Pure functions over immutable tables: safe from any thread.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace lfdem::store {

enum class JobState {
#define LFDEM_JOB_STATE(e, name, closed, follow) e,
#include "lfdem/store/job_states.def"
};

enum class JobAction {
#define LFDEM_JOB_ACTION(e, name, actor, plain) e,
#include "lfdem/store/job_states.def"
};

enum class JobActor { kUser, kWorker, kSystem };

// What a follower does on seeing a state (job_states.def's "follow" column).
enum class JobFollow { kFollow, kStopOk, kStopError };

struct JobTransition {
  JobAction action;
  JobState from;
  JobState to;
};

const char* job_state_name(JobState s);  // "queued", "running", ...
std::optional<JobState> parse_job_state(std::string_view name);
const std::vector<JobState>& all_job_states();  // in job_states.def order
// "queued, running, paused, completed, failed, cancelled" (for messages and documents).
std::string job_state_list();
std::vector<std::string> job_state_names();  // the names, in order (the OpenAPI enum)
// completed, failed, cancelled: a worker's late update never changes them.
bool is_closed(JobState s);
JobFollow job_follow(JobState s);
// A follower stops here: nothing will happen to the job without a user's action.
bool follower_stops(JobState s);

const char* job_action_name(JobAction a);  // "claim", "pause", ...
std::optional<JobAction> parse_job_action(std::string_view name);
const std::vector<JobAction>& all_job_actions();  // in job_states.def order
JobActor job_action_actor(JobAction a);
bool is_plain_action(JobAction a);  // JobStore::set_state may make it
// The job's worker, if any, still holds it after the action: a user's action (a pause or a
// cancel) never takes a job from the worker running it; the worker lets go once it has stopped.
bool action_keeps_owner(JobAction a);

const char* job_actor_name(JobActor a);    // "user", "worker", "system"
const char* job_follow_name(JobFollow f);  // "follow", "stop_ok", "stop_error"

const std::vector<JobTransition>& job_transitions();  // in job_states.def order
// Where `a` takes a job in state `from`; none when the action does not apply there.
std::optional<JobState> transition_target(JobAction a, JobState from);
// Some plain action leads from `from` to `to` (what JobStore::set_state accepts).
bool plain_transition_allowed(JobState from, JobState to);

// The states for which `pick` holds as an SQL list, "('completed','failed','cancelled')",
// to splice into a statement (the names are the table's own: no quoting issue).
std::string job_state_sql_list(const std::function<bool(JobState)>& pick);
// One state as an SQL literal, "'queued'".
std::string job_state_sql(JobState s);

}  // namespace lfdem::store
