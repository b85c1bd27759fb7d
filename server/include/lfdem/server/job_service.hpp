// The job API's logic, free of HTTP: each method takes the request's already-extracted
// inputs and returns a JSON document (or a table) or a Problem. Routes (routes.cpp) only map
// HTTP onto these calls. Holds references to the store, the control board and the counters,
// which are thread-safe, and no state of its own: THREAD-SAFE.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lfdem/server/control_board.hpp"
#include "lfdem/server/metrics.hpp"
#include "lfdem/server/problem.hpp"
#include "lfdem/server/spec_bridge.hpp"
#include "lfdem/store/env.hpp"
#include "lfdem/store/job_file.hpp"
#include "lfdem/store/job_store.hpp"

namespace lfdem::server {

struct Submitted {
  nlohmann::json job;
  bool created = true;  // false: an Idempotency-Key replay returned the first job
};

struct Table {
  std::vector<std::string> columns;  // "strain" first
  std::vector<std::vector<double>> rows;
  std::string to_csv() const;
  nlohmann::json to_json() const;
};

// Maps a store error onto an HTTP problem (not found 404, conflict 409, invalid 400,
// busy 503, anything else 500).
Problem problem_from(const store::Status& s, const std::string& field = {});

class JobService {
 public:
  JobService(store::JobStore& store, std::shared_ptr<store::Env> env, std::string data_dir,
             ControlBoard& board, Counters& counters);

  // Everything POST /v1/jobs checks before storing: the spec (check_submission) and, for
  // configuration.from_job, the parent's checkpoint, whose strain the returned spec pins.
  // Sweeps build their points through this too, so a point is refused exactly as a job would be.
  Outcome<Submission> prepare_submission(const nlohmann::json& body) const;
  Outcome<Submitted> submit(const nlohmann::json& body,
                            const std::optional<std::string>& idempotency_key);
  Outcome<nlohmann::json> get(const std::string& id) const;
  // The job's analysis.discard_strain (stored_discard_strain of its spec): the steady window
  // of /result, /msd and /structure.
  Outcome<double> discard_strain(const std::string& id) const;
  // state: "" or a state name; limit: "" or 1..1000; cursor: "" or a previous next_cursor.
  Outcome<nlohmann::json> list(const std::string& state, const std::string& limit,
                               const std::string& cursor) const;
  Outcome<nlohmann::json> cancel(const std::string& id);
  Outcome<nlohmann::json> pause(const std::string& id);
  Outcome<nlohmann::json> resume(const std::string& id);
  Outcome<nlohmann::json> extend(const std::string& id, const nlohmann::json& body);

  // columns: "" (all) or "a,b,c"; from_strain: "" or a number.
  Outcome<Table> timeseries(const std::string& id, const std::string& columns,
                            const std::string& from_strain) const;
  Outcome<nlohmann::json> result(const std::string& id) const;
  // A file of the job opened for download (store/job_file.hpp): only results.h5 and the
  // recorded checkpoints; 404 for any other name, 403 for a symlink or a non-regular file.
  Outcome<store::JobFile> open_file(const std::string& id, const std::string& name) const;

  // The data directory's disk, as /healthz shows it: {"state": "ok" | "full" | "unknown",
  // "free_bytes", "total_bytes"} (store::DiskSpace::full says when it is full).
  nlohmann::json disk_document() const;
  // A 507 naming the free space when the data directory's disk is full, for the routes that
  // create work (a submission would fail part-way, or leave a run unable to record its end).
  std::optional<Problem> refuse_when_disk_full() const;

  // The job document as served by GET /v1/jobs/{id}.
  nlohmann::json job_document(const store::Job& job) const;
  std::string metrics_text(int workers) const;
  // The store this service works on (the sweep service shares it).
  store::JobStore& store() const { return store_; }
  // Where the jobs' directories live, and the file environment their readers use.
  const std::string& data_dir() const { return data_dir_; }
  const std::shared_ptr<store::Env>& env() const { return env_; }

 private:
  // Writes a job's inline configuration to kInlineConfigurationFile in its directory.
  store::Status keep_inline_configuration(const std::string& id, const std::string& text) const;

  store::JobStore& store_;
  std::shared_ptr<store::Env> env_;
  std::string data_dir_;
  ControlBoard& board_;
  Counters& counters_;
};

}  // namespace lfdem::server
