// The sweep API's logic, free of HTTP: a sweep is a grid of run specs (axes over a base spec,
// product or zip, k replicas) served by jobs of the job store. Each method takes a request's
// extracted inputs and returns a document or a Problem; sweep_routes.cpp maps HTTP onto them.
// Documents are ordered_json so that the axes keep the user's order.
//
// Holds references to the job service, the store and the control board (all thread-safe) and
// no state of its own: THREAD-SAFE. Strains are dimensionless (cumulated shear strain).
//
// Rules (server/README.md has the user's version):
// - every point's spec is the base with each axis value set at its dotted path, validated by
//   check_submission (the one truth of which paths and values exist); a refusal is a 400 whose
//   field is the axis and whose detail names the grid point; nothing is stored;
// - a point whose canonical spec hash equals a completed job's, or a queued/running/paused
//   one's, reuses that job (reused: true) instead of running it again;
// - state and progress derive from the points' jobs; the table is built from each job's
//   /result (JobService::result), so the two always agree.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "lfdem/server/control_board.hpp"
#include "lfdem/server/job_service.hpp"
#include "lfdem/server/problem.hpp"
#include "lfdem/store/job_store.hpp"

namespace lfdem::server {

struct SweepSubmitted {
  nlohmann::ordered_json sweep;
  bool created = true;  // false: an Idempotency-Key replay returned the first sweep
};

// A sweep table: one row per point; cells are numbers, strings, booleans or null.
struct SweepTable {
  std::vector<std::string> columns;
  std::vector<std::vector<nlohmann::json>> rows;
  nlohmann::ordered_json to_json() const;
  std::string to_csv() const;  // header line; null -> empty; bool -> 0/1; numbers in their shortest round-trip text
  // The cells as the CSV writes them, unquoted (what analysis::read_flow_table reads).
  std::vector<std::vector<std::string>> text_rows() const;
};

// The table's columns for these axis paths, in order: point, the axes, replica, replicas,
// job_id, state, strain, stopped, error, then q_mean, q_std_error, q_drift for each q of
// result_quantities(). `replicas` is null on a (point, replica) row; a sweep with replicas > 1
// has after each point's replica rows one aggregated row: replica and job_id null, replicas
// the number of replicas with results, each q_mean their mean, q_std_error the larger of the
// propagated and the between-replica error (analysis::pool_replicas), q_drift true if any
// replica drifts, state their common state (null if they differ), strain their mean.
std::vector<std::string> sweep_table_columns(const std::vector<std::string>& axis_paths);

// The table of sweep `id` (404 for an unknown sweep); SweepService::table serves it.
Outcome<SweepTable> build_sweep_table(const JobService& jobs, const std::string& id);

// The {"sweep": ID, "stress_min": s1, "stress_max": s2} (or "rate_min", "rate_max") form of
// POST /v1/analysis/jamming-fit (sweep_jamming.cpp): the sweep table's fitted rows
// (analysis::read_flow_table: the aggregated rows when there are replicas) whose measured
// shear_stress_mean (shear_rate_mean) lies in the window, grouped per phi (the mean eta_r and
// the error of that mean, from eta_r_std_error), fitted by jamming_fit_reply with the body's
// weights/exponent/prefactor/seed. The reply adds "sweep": {"id", "window": "stress" | "rate",
// "<window>_min", "<window>_max", "groups": [{"phi", "eta_r", "eta_r_se", "points",
// "job_ids"}]}. 400 naming the field, 404 for an unknown sweep.
Outcome<nlohmann::json> sweep_jamming_fit(const JobService& jobs, const nlohmann::json& body);

// The {"sweep": ID} form of POST /v1/analysis/wyart-cates (sweep_jamming.cpp): every fitted row
// of the table as (phi, shear_stress_mean, eta_r_mean, eta_r_std_error), fitted by
// wyart_cates_reply; its "points" give each row's measured frictional fraction f_measured
// (frictional_contacts_per_particle / contacts_per_particle) beside the fitted f.
Outcome<nlohmann::json> sweep_wyart_cates(const JobService& jobs, const nlohmann::json& body);

class SweepService {
 public:
  SweepService(JobService& jobs, store::JobStore& store, ControlBoard& board);

  // body: {"name", "base", "axes", "replicas", "mode"} (see server/README.md).
  Outcome<SweepSubmitted> submit(const nlohmann::ordered_json& body,
                                 const std::optional<std::string>& idempotency_key);
  Outcome<nlohmann::ordered_json> get(const std::string& id) const;
  Outcome<nlohmann::ordered_json> list() const;
  // {"axes": {"path": [new values]}} merged into the axes (only new grid points are made), or
  // {"points": [{"path": v, ...}, ...]} giving every axis of the sweep.
  Outcome<nlohmann::ordered_json> add_points(const std::string& id,
                                             const nlohmann::ordered_json& body);
  // action: "cancel", "pause", "resume" or "retry"; applied to every job of the sweep whose
  // state allows it, the others left alone. The reply lists both.
  Outcome<nlohmann::ordered_json> act(const std::string& id, const std::string& action);
  Outcome<SweepTable> table(const std::string& id) const;

 private:
  nlohmann::ordered_json document(const store::Sweep& sweep, bool with_points) const;
  // Points are checked as POST /v1/jobs checks a job (JobService::prepare_submission).
  std::function<Outcome<Submission>(const nlohmann::json&)> submission_check() const {
    return [this](const nlohmann::json& body) { return jobs_.prepare_submission(body); };
  }

  JobService& jobs_;
  store::JobStore& store_;
  ControlBoard& board_;
};

}  // namespace lfdem::server
