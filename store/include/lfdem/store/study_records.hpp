// The plain records of a study as the job store keeps them (the JobStore methods that read and
// write them are in job_store.hpp). A study is a sweep of its own plus the list of decisions
// that placed its points: the daemon's planner (server/src/studies/) appends a decision, then
// carries it out (a new sweep point, or an extend of a point's job) and records the job it
// acted on. Plain data; JSON members are stored as text and interpreted by server/.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "lfdem/store/sweep_records.hpp"

namespace lfdem::store {

struct StudyDecisionRecord {
  int index = 0;             // 0, 1, ... in the order decided; never reused in a study
  std::string action;        // "add_phi", "extend" or "replica"
  std::string detail;        // JSON object: the planner's figures and reason (server/'s)
  std::optional<std::string> job_id;  // the job acted on; none until carried out
  std::string decided_at;    // ISO-8601 UTC
  std::optional<std::string> applied_at;
};

struct Study {
  std::string id;        // "st-000001", assigned in creation order, never reused
  std::string kind;      // "jamming"
  std::string sweep_id;  // the sweep holding the study's points
  std::string request;   // the request body, JSON text (key-sorted)
  std::string state;     // "running", "stopped", "failed" or "cancelled"
  std::optional<std::string> stopped;  // "target" or "budget" once stopped
  std::optional<std::string> reason;   // why it stopped or failed
  std::string created_at;
  std::string updated_at;
  std::vector<StudyDecisionRecord> decisions;  // by index
};

// A study with its sweep and its first decisions, stored in one transaction. Decision i of
// `decisions` is carried out by point i of sweep.points (its job id is recorded with it).
struct NewStudy {
  std::string kind = "jamming";
  std::string request;
  NewSweep sweep;
  std::vector<StudyDecisionRecord> decisions;  // index, action, detail (job_id, times: the store's)
};

}  // namespace lfdem::store
