// The route table (see routes_table.hpp) and the Router that registers handlers from it.
#include "api/routes_table.hpp"

#include "api/route_helpers.hpp"

#include <regex>
#include <set>
#include <stdexcept>

namespace lfdem::server {

const std::vector<RouteRow>& route_table() {
  using A = Access;
  static const std::vector<RouteRow> rows = {
      {"GET", "/healthz", "getHealth", "service", "Liveness: ok or stopping", A::kOpen, false},
      {"GET", "/metrics", "getMetrics", "service",
       "Prometheus metrics: jobs by state, steps/s, queue length", A::kToken, false},
      {"GET", "/v1/openapi.json", "getOpenApi", "service", "This document", A::kToken, false},
      {"GET", "/v1/version", "getVersion", "service",
       "The build: release number, git commit, build type and compiler", A::kToken, false,
       nullptr, "Version"},
      {"GET", "/v1/contract", "getContract", "service",
       "Routes, job states and transitions, time-series columns and spec keys, for clients",
       A::kToken, false, nullptr, "Contract"},
      {"GET", "/", "getDashboard", "dashboard",
       "The dashboard page: jobs, a job's plots, a sweep's flow curves", A::kStatic, false},
      {"GET", "/ui/{name}", "getDashboardFile", "dashboard",
       "The dashboard's scripts, style sheet and Chart.js, embedded in lfdemd", A::kStatic,
       false},
      {"POST", "/v1/jobs", "submitJob", "jobs", "Submit a run", A::kToken, true, "RunSpec", "Job"},
      {"GET", "/v1/jobs", "listJobs", "jobs", "List jobs, newest first, a page at a time",
       A::kToken, false, nullptr, "JobPage"},
      {"GET", "/v1/jobs/{id}", "getJob", "jobs", "One job", A::kToken, false, nullptr, "Job"},
      {"GET", "/v1/jobs/{id}/timeseries", "getJobTimeseries", "jobs",
       "The time series, while running and after", A::kToken, false, nullptr, "Timeseries"},
      {"GET", "/v1/jobs/{id}/result", "getJobResult", "jobs",
       "Steady-state means, blocking standard errors and drift flags", A::kToken, false, nullptr,
       "Result"},
      {"GET", "/v1/jobs/{id}/files/{name}", "getJobFile", "jobs",
       "Download results.h5, snapshots.h5 or a checkpoint file of the job", A::kToken, false},
      {"GET", "/v1/jobs/{id}/events", "getJobEvents", "jobs",
       "Server-sent events: progress with the job document, then end", A::kToken, false},
      {"GET", "/v1/jobs/{id}/msd", "getJobMsd", "analysis",
       "Per-species mean-square displacement against strain, with steady slopes", A::kToken,
       false},
      {"GET", "/v1/jobs/{id}/snapshots", "listJobSnapshots", "jobs",
       "The job's particle snapshots so far (index, strain)", A::kToken, false},
      {"GET", "/v1/jobs/{id}/snapshots/{k}", "getJobSnapshot", "jobs",
       "One snapshot as JSON, extended XYZ or a LAMMPS dump", A::kToken, false},
      {"GET", "/v1/jobs/{id}/structure", "getJobStructure", "analysis",
       "Layering psi and contacts by pair type per frame, g(r) over the steady window",
       A::kToken, false},
      {"POST", "/v1/jobs/{id}/cancel", "cancelJob", "jobs",
       "Cancel a queued, running or paused job", A::kToken, false, nullptr, "Job"},
      {"POST", "/v1/jobs/{id}/pause", "pauseJob", "jobs",
       "Checkpoint and stop a job; it keeps its place", A::kToken, false, nullptr, "Job"},
      {"POST", "/v1/jobs/{id}/resume", "resumeJob", "jobs", "Queue a paused job again",
       A::kToken, false, nullptr, "Job"},
      {"POST", "/v1/jobs/{id}/extend", "extendJob", "jobs",
       "Continue a completed job to a larger total strain", A::kToken, true, "Extend", "Job"},
      {"POST", "/v1/analysis/jamming-fit", "fitJamming", "analysis",
       "Fit phi_J in eta_r = (1 - phi/phi_J)^-2, weighted by the points' errors", A::kToken,
       true},
      {"POST", "/v1/analysis/relaxation-fit", "fitRelaxation", "analysis",
       "Fit y = A exp(-B strain) + C to a job's column or to points", A::kToken, true},
      {"POST", "/v1/analysis/wyart-cates", "fitWyartCates", "analysis",
       "Fit the Wyart-Cates phi_J0, phi_Jmu, sigma*, beta to a whole sweep", A::kToken, true},
      {"POST", "/v1/sweeps", "createSweep", "sweeps",
       "Create a sweep: one job per grid point", A::kToken, true},
      {"GET", "/v1/sweeps", "listSweeps", "sweeps", "All sweeps (summaries)", A::kToken, false},
      {"GET", "/v1/sweeps/{id}", "getSweep", "sweeps",
       "A sweep: axes, points with their jobs and states, progress", A::kToken, false},
      {"GET", "/v1/sweeps/{id}/table", "getSweepTable", "sweeps",
       "One row per point with each result quantity", A::kToken, false},
      {"POST", "/v1/sweeps/{id}/points", "addSweepPoints", "sweeps",
       "Add axis values or explicit points", A::kToken, true},
      {"POST", "/v1/sweeps/{id}/cancel", "cancelSweep", "sweeps",
       "Cancel every queued, running or paused job", A::kToken, false},
      {"POST", "/v1/sweeps/{id}/pause", "pauseSweep", "sweeps",
       "Pause every queued or running job", A::kToken, false},
      {"POST", "/v1/sweeps/{id}/resume", "resumeSweep", "sweeps",
       "Queue every paused job again", A::kToken, false},
      {"POST", "/v1/sweeps/{id}/retry", "retrySweep", "sweeps",
       "Requeue every failed job (error cleared)", A::kToken, false},
      {"POST", "/v1/studies/jamming", "createJammingStudy", "studies",
       "Start a jamming study that places its own points", A::kToken, true},
      {"POST", "/v1/studies/{id}/cancel", "cancelStudy", "studies",
       "Stop a study deciding and cancel its sweep's jobs", A::kToken, false},
      {"GET", "/v1/studies", "listStudies", "studies", "All studies (summaries)", A::kToken,
       false},
      {"GET", "/v1/studies/{id}", "getStudy", "studies",
       "A study: state, stopped, core_hours, decisions with reasons, the two fits", A::kToken,
       false},
  };
  return rows;
}

std::string route_pattern(const std::string& path) {
  std::string out;
  for (std::size_t i = 0; i < path.size();) {
    if (path[i] != '{') {
      const char c = path[i++];
      if (c == '.') out += "\\";
      out += c;
      continue;
    }
    const std::size_t close = path.find('}', i);
    const std::string name = path.substr(i + 1, close - i - 1);
    out += name == "id" ? "([A-Za-z0-9_.-]+)" : "([^/]+)";
    i = close + 1;
  }
  return out;
}

namespace {

// The compiled patterns, one per row, in table order.
const std::vector<std::regex>& compiled() {
  static const std::vector<std::regex> res = [] {
    std::vector<std::regex> v;
    for (const RouteRow& r : route_table()) v.emplace_back(route_pattern(r.path));
    return v;
  }();
  return res;
}

std::string key(const std::string& method, const std::string& path) {
  return method + " " + path;
}

}  // namespace

const RouteRow* find_route(const std::string& method, const std::string& path) {
  const auto& rows = route_table();
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (method == rows[i].method && std::regex_match(path, compiled()[i])) return &rows[i];
  return nullptr;
}

std::string allowed_methods(const std::string& path) {
  std::set<std::string> methods;  // sorted: "GET, POST"
  const auto& rows = route_table();
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (std::regex_match(path, compiled()[i])) methods.insert(rows[i].method);
  std::string out;
  for (const auto& m : methods) out += (out.empty() ? "" : ", ") + m;
  return out;
}

void Router::handle(const std::string& method, const std::string& path,
                    httplib::Server::Handler h) {
  const RouteRow* row = nullptr;
  for (const RouteRow& r : route_table())
    if (method == r.method && path == r.path) row = &r;
  if (!row) throw std::logic_error("route " + key(method, path) + " is not in route_table()");
  if (!done_.insert(key(method, path)).second)
    throw std::logic_error("route " + key(method, path) + " is installed twice");
  httplib::Server::Handler guarded = [row, cfg = cfg_, h = std::move(h)](
                                         const httplib::Request& req, httplib::Response& res) {
    if (admit(*row, cfg, req, res)) h(req, res);
  };
  if (method == "GET")
    http_.Get(route_pattern(path), std::move(guarded));
  else
    http_.Post(route_pattern(path), std::move(guarded));
}

void Router::finish() const {
  for (const RouteRow& r : route_table())
    if (!done_.count(key(r.method, r.path)))
      throw std::logic_error("route " + key(r.method, r.path) + " has no handler");
}

}  // namespace lfdem::server
