// The sweep table: one row per point, built from each point's job and its /result document
// (JobService::result), so that the table and /result always carry the same numbers. A point
// whose job or results cannot be read gets its error cell filled and empty numbers; the rest
// of the table is unaffected. A sweep with replicas > 1 also gets one aggregated row per point
// after its replicas' rows (replica null, replicas the count pooled; pool_replicas).
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "lfdem/analysis/flow_table.hpp"

#include "lfdem/server/json_number.hpp"
#include "lfdem/server/result_quantities.hpp"
#include "lfdem/number_text.hpp"
#include "lfdem/server/sweep_service.hpp"
#include "parse/sweep_grid.hpp"

namespace lfdem::server {

using nlohmann::json;
using nlohmann::ordered_json;

namespace {

// The cells a quantity contributes, from its entry in /result's "quantities".
const char* const kQuantityCells[] = {"mean", "std_error", "drift"};

// A cell as text: null empty, booleans 0/1, numbers %.17g, strings as they are.
std::string text_cell(const json& v) {
  if (v.is_null()) return "";
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  if (v.is_number_float()) return shortest_text(v.get<double>());
  if (v.is_number()) return v.dump();
  return v.is_string() ? v.get<std::string>() : v.dump();
}

std::string csv_cell(const json& v) {
  const std::string s = text_cell(v);
  if (v.is_null() || v.is_boolean() || v.is_number()) return s;
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

std::vector<std::string> sweep_table_columns(const std::vector<std::string>& axis_paths) {
  std::vector<std::string> cols = {"point"};
  cols.insert(cols.end(), axis_paths.begin(), axis_paths.end());
  for (const char* c : {"replica", "replicas", "job_id", "state", "strain", "stopped", "error"})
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

std::vector<std::vector<std::string>> SweepTable::text_rows() const {
  std::vector<std::vector<std::string>> out;
  for (const auto& r : rows) {
    std::vector<std::string> cells;
    for (const json& v : r) cells.push_back(text_cell(v));
    out.push_back(std::move(cells));
  }
  return out;
}

namespace {

double num(const json& v) {
  return v.is_number() ? v.get<double>() : std::numeric_limits<double>::quiet_NaN();
}


// The aggregated row of one point's replica rows (indices into `rows`), columns as `cols`.
std::vector<json> aggregate_row(const std::vector<std::string>& cols,
                                const std::vector<std::vector<json>>& rows,
                                const std::vector<std::size_t>& members, std::size_t n_axes) {
  auto at = [&](const std::string& name) {
    for (std::size_t i = 0; i < cols.size(); ++i)
      if (cols[i] == name) return i;
    return cols.size();
  };
  const std::vector<json>& first = rows[members.front()];
  std::vector<json> row(cols.size());
  for (std::size_t i = 0; i <= n_axes; ++i) row[i] = first[i];  // point and the axes
  const std::size_t state = at("state"), strain = at("strain"), error = at("error"),
                    replicas = at("replicas");
  json common = first[state];
  double strain_sum = 0;
  int strains = 0;
  for (std::size_t m : members) {
    if (rows[m][state] != common) common = json();
    if (rows[m][strain].is_number()) strain_sum += rows[m][strain].get<double>(), ++strains;
  }
  row[state] = common;
  row[strain] = strains ? json(strain_sum / strains) : json();
  int pooled = 0;
  for (const ResultQuantity& q : result_quantities()) {
    const std::string name = q.name;
    const std::size_t mean = at(name + "_mean"), se = at(name + "_std_error"),
                      drift = at(name + "_drift");
    std::vector<double> means, ses;
    json any_drift;
    for (std::size_t m : members) {
      means.push_back(num(rows[m][mean]));
      ses.push_back(num(rows[m][se]));
      if (rows[m][drift].is_boolean())
        any_drift = (any_drift.is_boolean() && any_drift.get<bool>()) || rows[m][drift].get<bool>();
    }
    const analysis::PooledEstimate e = analysis::pool_replicas(means, ses);
    row[mean] = finite_or_null(e.mean);
    row[se] = finite_or_null(e.std_error);
    row[drift] = any_drift;
    if (name == "eta_r") pooled = e.count;
  }
  row[replicas] = pooled;
  if (pooled < static_cast<int>(members.size()))
    row[error] = std::to_string(pooled) + " of " + std::to_string(members.size()) +
                 " replicas have results";
  return row;
}

}  // namespace

Outcome<SweepTable> build_sweep_table(const JobService& jobs, const std::string& id) {
  store::JobStore& store = jobs.store();
  auto sweep = store.get_sweep(id);
  if (!sweep.ok()) return problem_from(sweep.status());
  const SweepAxes axes = axes_from_store(sweep->axes);
  std::vector<std::string> paths;
  for (const SweepAxis& a : axes) paths.push_back(a.path);
  SweepTable t;
  t.columns = sweep_table_columns(paths);
  // The replicas of a point share its values; the aggregate follows the last of them.
  std::map<std::string, std::vector<std::size_t>> members;
  std::map<std::string, std::size_t> remaining;
  if (sweep->replicas > 1)
    for (const auto& p : sweep->points) ++remaining[p.values];
  for (const auto& p : sweep->points) {
    std::vector<json> row;
    row.push_back(p.index);
    const json values = json::parse(p.values, nullptr, false);
    for (const std::string& path : paths)
      row.push_back(values.is_object() && values.contains(path) ? values[path] : json());
    row.push_back(p.replica);
    row.push_back(json());  // replicas: set on aggregated rows only
    row.push_back(p.job_id);
    std::optional<std::string> error = p.error;
    json state, strain, stopped;
    auto job = store.get(p.job_id);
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
      auto result = jobs.result(p.job_id);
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
    if (sweep->replicas > 1) {
      members[p.values].push_back(t.rows.size() - 1);
      if (--remaining[p.values] == 0)
        t.rows.push_back(aggregate_row(t.columns, t.rows, members[p.values], paths.size()));
    }
  }
  return t;
}

Outcome<SweepTable> SweepService::table(const std::string& id) const {
  return build_sweep_table(jobs_, id);
}

}  // namespace lfdem::server
