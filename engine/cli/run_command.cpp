// lfdem run SPEC.json --out DIR: one simulation in the foreground.
//
// Everything that can reject the spec (parsing, the configuration file, the Simulation's own
// checks) happens before DIR is touched, so a rejected spec leaves no output behind. A spec
// starting from a daemon job (configuration.from_job) is one of those: only lfdemd can read it.
// With "until" the engine runs to until.max_strain and the loop stops where the one stopping
// rule (lfdem/analysis/stop_rule.hpp) says; the reason is printed on the last line.
// One output point can take longer than the progress interval for large N, so progress is
// reported by a second thread on a timer; it only reads the latest row under a mutex.
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include "args.hpp"
#include "commands.hpp"
#include "lfdem/analysis/stop_rule.hpp"
#include "lfdem/run_spec.hpp"
#include "lfdem/spec_docs.hpp"
#include "lfdem/simulation.hpp"
#include "lfdem/timeseries_csv.hpp"

namespace lfdem::cli {
namespace {

using Clock = std::chrono::steady_clock;

// The latest row and the wall time it arrived, shared with the reporter thread.
class ProgressBoard {
 public:
  ProgressBoard(const Simulation& sim, double target)
      : sim_(sim), target_(target), start_(Clock::now()), start_steps_(sim.live_progress().steps) {}

  void post(const Sample& s) {
    std::lock_guard<std::mutex> lock(m_);
    last_ = s;
    last_at_ = Clock::now();
  }

  void finish() {
    {
      std::lock_guard<std::mutex> lock(m_);
      done_ = true;
    }
    cv_.notify_all();
  }

  // Prints one line every `period` until finish().
  void report_until_done(std::chrono::milliseconds period) {
    std::unique_lock<std::mutex> lock(m_);
    while (!cv_.wait_for(lock, period, [this] { return done_; })) print_locked();
  }

  void print_final() {
    std::lock_guard<std::mutex> lock(m_);
    print_locked();
  }

 private:
  void print_locked() const {
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    const double at = std::chrono::duration<double>(last_at_ - start_).count();
    // Strain and steps are live (the engine publishes them every step); eta_r is the latest
    // row's, and its age is said when rows are far apart.
    const Simulation::LiveProgress live = sim_.live_progress();
    char rate[32] = "-";
    if (elapsed > 0) std::snprintf(rate, sizeof rate, "%.1f", (live.steps - start_steps_) / elapsed);
    char age[48] = "";
    if (elapsed - at > 2.5) std::snprintf(age, sizeof age, "  (eta_r of strain %.6g)", last_.strain);
    std::fprintf(stderr, "strain %.6g / %.6g  eta_r %.6g  steps/s %s  elapsed %.1f s%s\n",
                 live.strain, target_, last_.eta_r, rate, elapsed, age);
    std::fflush(stderr);
  }

  const Simulation& sim_;
  const double target_;
  const Clock::time_point start_;
  const std::uint64_t start_steps_;
  std::mutex m_;
  std::condition_variable cv_;
  Sample last_;
  Clock::time_point last_at_ = start_;
  bool done_ = false;
};

int spec_error(const Error& e) {
  std::fprintf(stderr, "error: %s: %s\n", e.field.c_str(), e.reason.c_str());
  return kExitUsage;
}

int failed(const std::string& message) {
  std::fprintf(stderr, "error: %s\n", message.c_str());
  return kExitFailed;
}

// Runs the simulation until `stop` says so (at the latest at the engine's target strain),
// writing rows to `csv` and posting them to `board`.
int run_loop(Simulation& sim, analysis::StopTracker& stop, TimeseriesCsvWriter& csv,
             ProgressBoard& board, const std::string& csv_path) {
  Sample row;
  Status st = sim.sample_now(row);
  if (!st.ok) return failed("at strain 0: " + st.message);
  if (!csv.write(row)) return failed("cannot write " + csv_path);
  board.post(row);
  stop.add(row.strain, row.eta_r);
  while (stop.decision() == analysis::StopDecision::kContinue && !sim.finished()) {
    st = sim.advance(row);
    if (!st.ok) return failed("at strain " + std::to_string(sim.strain()) + ": " + st.message);
    if (!csv.write(row)) return failed("cannot write " + csv_path);
    board.post(row);
    stop.add(row.strain, row.eta_r);
  }
  return kExitOk;
}

// "stopped: converged at strain 3.41 (eta_r 12.3 +- 0.2, relative error 0.016 ...)".
void print_stop(const Simulation& sim, const RunSpec& spec, const analysis::StopTracker& stop) {
  if (!spec.until) return;
  const analysis::SteadyEstimate e = stop.estimate();
  std::fprintf(stderr,
               "stopped: %s at strain %.6g (eta_r %.6g +- %.3g, relative error %.3g, plateau %s; "
               "until.rel_error %.3g)\n",
               analysis::stop_decision_name(stop.decision()), sim.strain(), e.mean, e.std_error,
               e.relative_error(), e.plateau ? "yes" : "no", spec.until->rel_error);
}

}  // namespace

int run_command(const std::vector<std::string>& args) {
  std::string spec_file, out_dir;
  CLI::App app("Run the simulation described by the JSON run spec in the foreground. Writes\n"
               "DIR/spec.json (the spec with every default filled in) and DIR/timeseries.csv\n"
               "(one row per output point, from strain 0). Exit status: 0 success, 1 the run\n"
               "failed, 2 bad usage or a rejected spec.",
               "lfdem run");
  app.add_option("SPEC.json", spec_file, "the run spec (JSON)")->required();
  app.add_option("-o,--out", out_dir, "the output directory DIR (created)")->required();
  app.footer(spec_summary());
  if (const std::optional<int> rc = parse_command_line(app, args)) return *rc;
  const Result<RunSpec> parsed = load_run_spec_file(spec_file);
  if (!parsed.ok()) return spec_error(parsed.error());
  const RunSpec& spec = *parsed;

  if (spec.configuration.kind == ConfigurationSource::Kind::Generate)
    std::fprintf(stderr, "generating %d particles (phi %.6g, size ratio %.6g, seed %llu)\n",
                 spec.configuration.generate.particles, spec.configuration.generate.phi,
                 spec.configuration.generate.size_ratio,
                 static_cast<unsigned long long>(spec.configuration.generate.seed));
  const Result<Configuration> conf = build_configuration(spec);
  if (!conf.ok()) return spec_error(conf.error());

  std::unique_ptr<Simulation> sim;
  try {
    sim = std::make_unique<Simulation>(spec.run, *conf);
  } catch (const std::invalid_argument& e) {
    // The engine's messages start with the field path, like the spec's.
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitUsage;
  } catch (const std::exception& e) {
    return failed(e.what());
  }

  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) return failed("cannot create " + out_dir + ": " + ec.message());
  const std::string spec_path = (fs::path(out_dir) / "spec.json").string();
  {
    std::ofstream f(spec_path);
    f << spec.canonical.dump(2) << '\n';
    if (!f) return failed("cannot write " + spec_path);
  }
  const std::string csv_path = (fs::path(out_dir) / "timeseries.csv").string();
  std::ofstream csv_file(csv_path);
  if (!csv_file) return failed("cannot write " + csv_path);
  TimeseriesCsvWriter csv(csv_file);

  if (spec.until)
    std::fprintf(stderr,
                 "running to strain %.6g, then until the relative error of eta_r is <= %.3g "
                 "(at most strain %.6g) (spec %s), writing %s\n",
                 spec.strain, spec.until->rel_error, spec.until->max_strain,
                 spec_hash(spec).c_str(), csv_path.c_str());
  else
    std::fprintf(stderr, "running to strain %.6g (spec %s), writing %s\n", spec.strain,
                 spec_hash(spec).c_str(), csv_path.c_str());
  ProgressBoard board(*sim, spec.run.target_strain);
  analysis::StopTracker stop(spec.stop_rule());
  std::thread reporter([&board] { board.report_until_done(std::chrono::seconds(2)); });
  int rc = kExitFailed;
  try {
    rc = run_loop(*sim, stop, csv, board, csv_path);
  } catch (const std::exception& e) {
    rc = failed(e.what());
  }
  board.finish();
  reporter.join();
  board.print_final();
  if (rc == kExitOk) print_stop(*sim, spec, stop);
  return rc;
}

}  // namespace lfdem::cli
