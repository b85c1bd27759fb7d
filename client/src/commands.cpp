// The lfdemctl commands.
#include "commands.hpp"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <thread>

#include "command_context.hpp"
#include "contract.hpp"
#include "format.hpp"
#include "inline_configuration.hpp"
#include "structure_commands.hpp"
#include "study_commands.hpp"
#include "sweep_commands.hpp"

namespace lfdemctl {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

namespace route = contract::route;

// Prints a JSON response body as-is (--json) or through a formatter.
int print_doc(Ctx& c, const ApiResponse& r, const std::function<std::string(const json&)>& human) {
  if (!r.ok()) return fail(c, r);
  json j = json::parse(r.body, nullptr, false);
  if (!j.is_object()) {
    c.err << "error: the server sent invalid JSON\n";
    return kExitServer;
  }
  if (c.inv.json)
    c.out << j.dump(2) << "\n";
  else
    c.out << human(j);
  return kExitOk;
}

int wait_for_end(Ctx& c, const std::string& id, json& job) {
  for (;;) {
    ApiResponse r = c.api.get(route_path(route::getJob, id));
    if (!r.ok()) return fail(c, r);
    job = json::parse(r.body, nullptr, false);
    if (follower_stops(state_of(job))) return kExitOk;
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
}

// 0 for a run that stopped well (completed, or paused by someone and can be resumed: the
// contract's stop_ok), 1 otherwise.
int exit_for_state(const json& job) { return stopped_ok(state_of(job)) ? kExitOk : kExitServer; }

int cmd_submit(Ctx& c) {
  json spec;
  std::string error;
  if (!load_spec_for_submit(c.inv.positional[0], spec, error)) {
    c.err << "error: " << error << "\n";
    return kExitUsage;
  }
  if (c.inv.has("--name")) spec["name"] = c.inv.get("--name");
  if (c.inv.has("--priority")) {
    try {
      spec["priority"] = std::stoi(c.inv.get("--priority"));
    } catch (...) {
      c.err << "error: --priority needs an integer\n";
      return kExitUsage;
    }
  }
  std::vector<std::pair<std::string, std::string>> headers;
  if (c.inv.has("--idempotency-key"))
    headers.emplace_back("Idempotency-Key", c.inv.get("--idempotency-key"));
  ApiResponse r = c.api.post(route::submitJob, spec.dump(), headers);
  if (!r.ok()) return fail(c, r);
  json job = json::parse(r.body, nullptr, false);
  if (!job.is_object()) {
    c.err << "error: the server sent no job document\n";
    return kExitServer;
  }
  const std::string id = id_string(job.value("id", json()));
  if (!c.inv.flags.count("--wait")) {
    if (c.inv.json)
      c.out << job.dump(2) << "\n";
    else
      c.out << "submitted job " << id << " (" << state_of(job) << ")\n";
    return kExitOk;
  }
  if (!c.inv.json) c.out << "submitted job " << id << ", waiting...\n" << std::flush;
  int rc = wait_for_end(c, id, job);
  if (rc != kExitOk) return rc;
  c.out << (c.inv.json ? job.dump(2) + "\n" : format_job(job));
  return exit_for_state(job);
}

int cmd_list(Ctx& c) {
  json all = json::array();
  std::string cursor;
  for (;;) {
    std::string q =
        std::string(route::listJobs) + "?limit=" + url_encode(c.inv.get("--limit", "100"));
    if (c.inv.has("--state")) q += "&state=" + url_encode(c.inv.get("--state"));
    if (!cursor.empty()) q += "&cursor=" + url_encode(cursor);
    ApiResponse r = c.api.get(q);
    if (!r.ok()) return fail(c, r);
    json page = json::parse(r.body, nullptr, false);
    if (!page.is_object()) {
      c.err << "error: the server sent no job list\n";
      return kExitServer;
    }
    for (const auto& j : page.value("jobs", json::array())) all.push_back(j);
    const json next = page.value("next_cursor", json());
    // With an explicit --limit the user asked for one page.
    if (!next.is_string() || c.inv.has("--limit")) break;
    cursor = next.get<std::string>();
  }
  if (c.inv.json) {
    c.out << json{{"jobs", all}}.dump(2) << "\n";
    return kExitOk;
  }
  // The table shows the steady mean of eta_r (/result, strain >= analysis.discard_strain), not
  // the last row's value: asked only of jobs already past their discard strain.
  for (json& j : all) {
    const double strain = j.value("progress", json::object()).value("strain", 0.0);
    const json& spec = j.value("spec", json::object());
    const double discard = spec.value("analysis", json::object()).value("discard_strain", 0.0);
    if (!(strain >= discard) || !j.contains("id")) continue;
    ApiResponse r = c.api.get(route_path(route::getJobResult, id_string(j["id"])));
    if (!r.ok()) continue;
    const json res = json::parse(r.body, nullptr, false);
    if (res.is_object() && res.contains("quantities") && res["quantities"].contains("eta_r"))
      j["steady_eta_r"] = res["quantities"]["eta_r"];
  }
  c.out << format_job_table(all);
  return kExitOk;
}

int cmd_watch(Ctx& c) {
  const std::string id = c.inv.positional[0];
  const bool tty = !c.inv.json && isatty(STDOUT_FILENO);
  json last;
  std::string last_line;  // not a TTY: a line is written only when it says something new
  auto show = [&](const json& job) {
    if (!job.is_object()) return;
    last = job;
    if (c.inv.json) {
      c.out << job.dump() << "\n" << std::flush;
    } else if (tty) {
      c.out << "\r" << progress_line(job, 30) << "\033[K" << std::flush;
    } else if (std::string line = progress_line(job, 20); line != last_line) {
      c.out << line << "\n" << std::flush;
      last_line = std::move(line);
    }
  };
  bool use_sse = !c.inv.flags.count("--poll");
  if (use_sse) {
    ApiResponse r = c.api.events(route_path(route::getJobEvents, id), [&](const std::string& ev,
                                                              const std::string& data) {
      json job = json::parse(data, nullptr, false);
      if (ev == "progress" && job.is_object()) show(job);
      return ev != "end";
    });
    // A server that has no watcher slot left answers 429/503: fall back to polling.
    if (r.status == 429 || r.status == 503)
      use_sse = false;
    else if (!r.ok())
      return fail(c, r);
  }
  while (!use_sse && !follower_stops(state_of(last))) {
    ApiResponse r = c.api.get(route_path(route::getJob, id));
    if (!r.ok()) return fail(c, r);
    show(json::parse(r.body, nullptr, false));
    if (!follower_stops(state_of(last)))
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  if (tty) c.out << "\n";
  if (!last.is_object() || !follower_stops(state_of(last))) {
    ApiResponse r = c.api.get(route_path(route::getJob, id));
    if (!r.ok()) return fail(c, r);
    last = json::parse(r.body, nullptr, false);
  }
  return exit_for_state(last);
}

int cmd_timeseries(Ctx& c) {
  std::string q = route_path(route::getJobTimeseries, c.inv.positional[0]) + "?format=";
  const bool csv = c.inv.has("--csv");
  q += csv ? "csv" : "json";
  if (c.inv.has("--columns")) q += "&columns=" + url_encode(c.inv.get("--columns"));
  if (c.inv.has("--from-strain")) q += "&from_strain=" + url_encode(c.inv.get("--from-strain"));
  if (!csv) return print_doc(c, c.api.get(q), format_timeseries);
  const std::string file = c.inv.get("--csv");
  if (file == "-") {
    ApiResponse r = c.api.download(q, c.out);
    return r.ok() ? kExitOk : fail(c, r);
  }
  std::ofstream f(file, std::ios::binary);
  if (!f) {
    c.err << "error: cannot write " << file << "\n";
    return kExitUsage;
  }
  ApiResponse r = c.api.download(q, f);
  if (!r.ok()) return fail(c, r);
  if (!c.inv.json) c.out << "wrote " << file << "\n";
  return kExitOk;
}

int cmd_action(Ctx& c, const std::string& action, const char* path, const json& body) {
  ApiResponse r = c.api.post(route_path(path, c.inv.positional[0]), body.dump());
  return print_doc(c, r, [&](const json& job) {
    return action + ": job " + id_string(job.value("id", json())) + " is now " +
           state_of(job) + "\n";
  });
}

int cmd_download(Ctx& c) {
  const std::string name = c.inv.positional[1];
  return download_to_file(c, route_path(route::getJobFile, c.inv.positional[0], name),
                          c.inv.get("-o", fs::path(name).filename().string()));
}

}  // namespace

bool load_spec_for_submit(const std::string& path, json& spec, std::string& error) {
  if (!read_json_object_file(path, "spec", spec, error)) return false;
  if (spec.contains("base") && spec.contains("axes")) {
    error = path + ": this is a sweep body (base and axes): use `lfdemctl sweep submit " + path + "`";
    return false;
  }
  auto conf = spec.find("configuration");
  if (conf != spec.end()) return inline_configuration_file(*conf, path, error);
  return true;
}

int run_command(const Invocation& inv, ApiClient& api, std::ostream& out, std::ostream& err) {
  Ctx c{inv, api, out, err};
  const std::string& cmd = inv.command;
  if (cmd.rfind("sweep ", 0) != 0 && cmd != "submit" && !inv.positional.empty() &&
      inv.positional[0].rfind("s-", 0) == 0) {
    err << "error: that is a sweep id: use `lfdemctl sweep "
        << (cmd == "status" ? "status " + inv.positional[0] : std::string("--help")) << "`\n";
    return kExitUsage;
  }
  if (cmd == "submit") return cmd_submit(c);
  if (cmd == "list") return cmd_list(c);
  if (cmd == "status")
    return print_doc(c, api.get(route_path(route::getJob, inv.positional[0])), format_job);
  if (cmd == "watch") return cmd_watch(c);
  if (cmd == "timeseries") return cmd_timeseries(c);
  if (cmd == "result")
    return print_doc(c, api.get(route_path(route::getJobResult, inv.positional[0])),
                     format_result);
  if (cmd == "cancel") return cmd_action(c, cmd, route::cancelJob, json::object());
  if (cmd == "pause") return cmd_action(c, cmd, route::pauseJob, json::object());
  if (cmd == "resume") return cmd_action(c, cmd, route::resumeJob, json::object());
  if (cmd == "extend") {
    double s = 0;
    try {
      s = std::stod(inv.get("--strain"));
    } catch (...) {
      err << "error: --strain needs a number\n";
      return kExitUsage;
    }
    return cmd_action(c, "extend", route::extendJob, json{{"strain", s}});
  }
  if (cmd == "download") return cmd_download(c);
  if (cmd.rfind("sweep ", 0) == 0) return run_sweep_command(inv, api, out, err);
  if (cmd.rfind("study ", 0) == 0) return run_study_command(inv, api, out, err);
  if (is_structure_command(cmd)) return run_structure_command(inv, api, out, err);
  err << "error: unknown command " << cmd << "\n";
  return kExitUsage;
}

}  // namespace lfdemctl
