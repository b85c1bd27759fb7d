// The sweep table: one row per point, built from each point's job and its /result document
// (JobService::result), so that the table and /result always carry the same numbers. A point
// whose job or results cannot be read gets its error cell filled and empty numbers; the rest
// of the table is unaffected.
#include <cmath>
#include <cstdio>

#include "lfdem/server/result_quantities.hpp"
#include "lfdem/number_text.hpp"
#include "lfdem/server/sweep_service.hpp"
#include "sweep_grid.hpp"

namespace lfdem::server {

using nlohmann::json;
using nlohmann::ordered_json;

namespace {

// The cells a quantity contributes, from its entry in /result's "quantities".
const char* const kQuantityCells[] = {"mean", "std_error", "drift"};

std::string csv_cell(const json& v) {
  if (v.is_null()) return "";
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  if (v.is_number_float()) return shortest_text(v.get<double>());
  if (v.is_number()) return v.dump();
  const std::string s = v.is_string() ? v.get<std::string>() : v.dump();
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

std::vector<std::string> sweep_table_columns(const std::vector<std::string>& axis_paths) {
  std::vector<std::string> cols = {"point"};
  cols.insert(cols.end(), axis_paths.begin(), axis_paths.end());
  for (const char* c : {"replica", "job_id", "state", "strain", "stopped", "error"})
    cols.push_back(c);
  for (const ResultQuantity& q : result_quantities())
    for (const char* cell : kQuantityCells) cols.push_back(std::string(q.name) + "_" + cell);
  return cols;
}

ordered_json SweepTable::to_json() const {
  ordered_json out_rows = ordered_json::array();
  for (const auto& r : rows) {
    ordered_json row = ordered_json::array();
    for (const json& v : r) row.push_back(ordered_json::parse(v.dump()));
    out_rows.push_back(std::move(row));
  }
  return ordered_json{{"columns", columns}, {"rows", std::move(out_rows)}};
}

std::string SweepTable::to_csv() const {
  std::string out;
  for (std::size_t i = 0; i < columns.size(); ++i) out += (i ? "," : "") + csv_cell(columns[i]);
  out += "\n";
  for (const auto& r : rows) {
    for (std::size_t i = 0; i < r.size(); ++i) out += (i ? "," : "") + csv_cell(r[i]);
    out += "\n";
  }
  return out;
}

Outcome<SweepTable> SweepService::table(const std::string& id) const {
  auto sweep = store_.get_sweep(id);
  if (!sweep.ok()) return problem_from(sweep.status());
  const SweepAxes axes = axes_from_store(sweep->axes);
  std::vector<std::string> paths;
  for (const SweepAxis& a : axes) paths.push_back(a.path);
  SweepTable t;
  t.columns = sweep_table_columns(paths);
  for (const auto& p : sweep->points) {
    std::vector<json> row;
    row.push_back(p.index);
    const json values = json::parse(p.values, nullptr, false);
    for (const std::string& path : paths)
      row.push_back(values.is_object() && values.contains(path) ? values[path] : json());
    row.push_back(p.replica);
    row.push_back(p.job_id);
    std::optional<std::string> error = p.error;
    json state, strain, stopped;
    auto job = store_.get(p.job_id);
    if (job.ok()) {
      state = store::job_state_name(job->state);
      strain = job->progress.strain;
      if (!error && job->state == store::JobState::kFailed)
        error = job->error.value_or("failed (no reason recorded)");
    } else if (!error) {
      error = "cannot read job " + p.job_id + ": " + job.status().message();
    }
    json quantities;
    if (job.ok()) {
      auto result = jobs_.result(p.job_id);
      if (result.ok()) {
        quantities = result.value().value("quantities", json::object());
        stopped = result.value().value("stopped", json());
      } else if (!error) {
        error = "cannot read the results of job " + p.job_id + ": " + result.problem().detail;
      }
    }
    row.push_back(state);
    row.push_back(strain);
    row.push_back(stopped);
    row.push_back(error ? json(*error) : json());
    for (const ResultQuantity& rq : result_quantities())
      for (const char* cell : kQuantityCells) {
        const std::string q = rq.name;
        const json* entry = quantities.is_object() && quantities.contains(q) ? &quantities[q]
                                                                             : nullptr;
        row.push_back(entry && entry->is_object() ? entry->value(cell, json()) : json());
      }
    t.rows.push_back(std::move(row));
  }
  return t;
}

}  // namespace lfdem::server
