// The lifecycle functions of job_lifecycle.hpp, each an expansion of job_states.def.
#include "lfdem/store/job_lifecycle.hpp"

namespace lfdem::store {

const char* job_state_name(JobState s) {
  switch (s) {
#define LFDEM_JOB_STATE(e, name, closed, follow) \
  case JobState::e: return name;
#include "lfdem/store/job_states.def"
  }
  return "unknown";
}

std::optional<JobState> parse_job_state(std::string_view name) {
  for (JobState s : all_job_states())
    if (name == job_state_name(s)) return s;
  return std::nullopt;
}

const std::vector<JobState>& all_job_states() {
  static const std::vector<JobState> kAll = {
#define LFDEM_JOB_STATE(e, name, closed, follow) JobState::e,
#include "lfdem/store/job_states.def"
  };
  return kAll;
}

std::vector<std::string> job_state_names() {
  std::vector<std::string> out;
  for (JobState s : all_job_states()) out.emplace_back(job_state_name(s));
  return out;
}

std::string job_state_list() {
  std::string out;
  for (JobState s : all_job_states())
    out += (out.empty() ? "" : ", ") + std::string(job_state_name(s));
  return out;
}

bool is_closed(JobState s) {
  switch (s) {
#define LFDEM_JOB_STATE(e, name, closed, follow) \
  case JobState::e: return closed;
#include "lfdem/store/job_states.def"
  }
  return false;
}

JobFollow job_follow(JobState s) {
  switch (s) {
#define LFDEM_JOB_STATE(e, name, closed, follow) \
  case JobState::e: return JobFollow::follow;
#include "lfdem/store/job_states.def"
  }
  return JobFollow::kFollow;
}

bool follower_stops(JobState s) { return job_follow(s) != JobFollow::kFollow; }

const char* job_action_name(JobAction a) {
  switch (a) {
#define LFDEM_JOB_ACTION(e, name, actor, plain) \
  case JobAction::e: return name;
#include "lfdem/store/job_states.def"
  }
  return "unknown";
}

std::optional<JobAction> parse_job_action(std::string_view name) {
  for (JobAction a : all_job_actions())
    if (name == job_action_name(a)) return a;
  return std::nullopt;
}

const std::vector<JobAction>& all_job_actions() {
  static const std::vector<JobAction> kAll = {
#define LFDEM_JOB_ACTION(e, name, actor, plain) JobAction::e,
#include "lfdem/store/job_states.def"
  };
  return kAll;
}

JobActor job_action_actor(JobAction a) {
  switch (a) {
#define LFDEM_JOB_ACTION(e, name, actor, plain) \
  case JobAction::e: return JobActor::actor;
#include "lfdem/store/job_states.def"
  }
  return JobActor::kUser;
}

bool is_plain_action(JobAction a) {
  switch (a) {
#define LFDEM_JOB_ACTION(e, name, actor, plain) \
  case JobAction::e: return plain;
#include "lfdem/store/job_states.def"
  }
  return false;
}

bool action_keeps_owner(JobAction a) { return job_action_actor(a) == JobActor::kUser; }

const char* job_actor_name(JobActor a) {
  switch (a) {
    case JobActor::kUser: return "user";
    case JobActor::kWorker: return "worker";
    case JobActor::kSystem: return "system";
  }
  return "unknown";
}

const char* job_follow_name(JobFollow f) {
  switch (f) {
    case JobFollow::kFollow: return "follow";
    case JobFollow::kStopOk: return "stop_ok";
    case JobFollow::kStopError: return "stop_error";
  }
  return "unknown";
}

const std::vector<JobTransition>& job_transitions() {
  static const std::vector<JobTransition> kAll = {
#define LFDEM_JOB_TRANSITION(action, from, to) \
  {JobAction::action, JobState::from, JobState::to},
#include "lfdem/store/job_states.def"
  };
  return kAll;
}

std::optional<JobState> transition_target(JobAction a, JobState from) {
  for (const JobTransition& t : job_transitions())
    if (t.action == a && t.from == from) return t.to;
  return std::nullopt;
}

bool plain_transition_allowed(JobState from, JobState to) {
  for (const JobTransition& t : job_transitions())
    if (t.from == from && t.to == to && is_plain_action(t.action)) return true;
  return false;
}

std::string job_state_sql(JobState s) { return std::string("'") + job_state_name(s) + "'"; }

std::string job_state_sql_list(const std::function<bool(JobState)>& pick) {
  std::string out;
  for (JobState s : all_job_states())
    if (pick(s)) out += (out.empty() ? "" : ",") + job_state_sql(s);
  return "(" + out + ")";
}

}  // namespace lfdem::store
