// A study's runs as its planner sees them, read from its sweep and the jobs' results, and the
// carrying out of one decision. Private to server/src/studies. Thread-safe (reads through the
// thread-safe JobService and store).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lfdem/analysis/study_planner.hpp"
#include "lfdem/server/job_service.hpp"
#include "parse/study_body.hpp"

namespace lfdem::server {

struct StudyRuns {
  std::vector<analysis::StudyRun> runs;  // one per sweep point of a regime, in point order
  std::vector<int> point;                // the sweep point of each run
  std::vector<std::string> job_id;       // its job
  std::vector<int> replica;
  double core_hours = 0;                 // over the sweep's distinct jobs
};

// The runs of `sweep` for study request `r`; a job that cannot be read is a 500-ish Problem
// (the pass is tried again later).
Outcome<StudyRuns> study_runs(const JobService& jobs, const store::Sweep& sweep,
                              const JammingStudyRequest& r);

// A stored study's request, parsed again (the check is the submission's).
Outcome<JammingStudyRequest> stored_study_request(const store::Study& study,
                                                  const SubmissionCheck& check);

}  // namespace lfdem::server
