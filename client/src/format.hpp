// Human-readable rendering of lfdemd's JSON documents (job, job list, result, time series) and
// the watch progress line. Pure functions of their arguments; thread-safe.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace lfdemctl {

// The job id as it appears in URLs, whether the server sends a number or a string.
std::string id_string(const nlohmann::json& id);

// The "state" member of a job document; empty for anything else (null, not an object).
std::string state_of(const nlohmann::json& job);

std::string format_job(const nlohmann::json& job);
// Array of job documents; a job's "steady_eta_r" (its /result eta_r estimate) fills ETA_R.
std::string format_job_table(const nlohmann::json& jobs);
std::string format_result(const nlohmann::json& result);
std::string format_timeseries(const nlohmann::json& ts);   // {"columns":[...],"rows":[...]}

// One progress line: "[#####.....]  45.0%  strain 0.135/0.300  eta_r 12.3  left 5s".
// width is the bar's number of cells.
std::string progress_line(const nlohmann::json& job, int width);

// "1h02m", "3m05s", "12s", "-" for unknown.
std::string format_duration(double seconds);

}  // namespace lfdemctl
