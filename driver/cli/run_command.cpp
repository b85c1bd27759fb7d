// lfdem run SPEC.json --out DIR: one run in the foreground through the run driver, its host keeping
// no job record and no checkpoints (timeseries.csv is the series of record). Whatever can reject
// the spec (parse, configuration, engine checks, from_job: lfdemd's) comes before DIR is touched.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <thread>
#include <vector>

#include "args.hpp"
#include "commands.hpp"
#include "lfdem/build_info.hpp"
#include "lfdem/analysis/steady_state.hpp"
#include "lfdem/driver/run_driver.hpp"
#include "lfdem/number_text.hpp"
#include "lfdem/spec_docs.hpp"
#include "progress_printer.hpp"

namespace lfdem::cli {
namespace {

class ForegroundHost final : public driver::RunHost {
 public:
  ProgressPrinter* printer = nullptr;
  Result<store::CheckpointSearch> find_checkpoint() override { return store::CheckpointSearch{}; }
  Result<EngineState> parent_state(const ConfigurationSource& src) override {
    return Error::invalid("configuration.from_job", "names a job of the daemon (" + src.from_job +
                                                        "); only lfdemd, which holds the job store, "
                                                        "can start from its state");
  }
  Status record_checkpoint(const store::CheckpointWritten&) override { return {}; }
  void progress(const driver::RunProgress& p, bool) override {
    if (printer && p.eta_r) printer->post(p.strain, *p.eta_r);
  }
  driver::StopKind stop_requested() override { return driver::StopKind::kNone; }
  void log(const std::string& m) override { std::fprintf(stderr, "%s\n", m.c_str()); }
};

// Keeps the rows for the closing summary (timeseries.csv is written by its own writer).
class RowKeeper final : public driver::OutputWriter {
 public:
  std::vector<Sample> kept_rows;
  Status rewind(std::uint64_t, double) override { return {}; }
  Status write(const Sample& row, const Simulation&) override {
    kept_rows.push_back(row);
    return {};
  }
  std::uint64_t rows() const override { return kept_rows.size(); }
};

// The closing summary: the steady means +- blocking errors over strain >= discard_strain of the
// quantities /result reports first, with steps and wall time. Significant digits throughout.
void print_summary(const RunSpec& spec, const std::vector<Sample>& rows, double wall_seconds) {
  std::vector<double> strain;
  for (const Sample& s : rows) strain.push_back(s.strain);
  const double steps = rows.empty() ? 0 : rows.back().steps;
  std::fprintf(stderr, "summary: %zu rows to strain %s, %s steps, wall %s s\n", rows.size(),
               significant_text(strain.empty() ? 0 : strain.back()).c_str(),
               shortest_text(steps).c_str(), significant_text(wall_seconds, 3).c_str());
  struct Quantity {
    const char* name;
    double Sample::*member;
  };
  const Quantity quantities[] = {{"eta_r", &Sample::eta_r},
                                 {"N1", &Sample::N1},
                                 {"N2", &Sample::N2},
                                 {"pressure", &Sample::pressure},
                                 {"contacts_per_particle", &Sample::contacts_per_particle}};
  bool any = false;
  for (const Quantity& q : quantities) {
    std::vector<double> v;
    for (const Sample& s : rows) v.push_back(s.*(q.member));
    const analysis::SteadyEstimate e = analysis::steady_estimate(strain, v, spec.discard_strain);
    if (!e.valid()) continue;
    if (!any)
      std::fprintf(stderr, "steady state (strain >= %s, %zu rows):\n",
                   significant_text(spec.discard_strain).c_str(), e.samples);
    any = true;
    const std::string mean = e.has_error() ? mean_text(e.mean, e.std_error) : significant_text(e.mean);
    std::fprintf(stderr, "  %-22s %s +- %s%s\n", q.name, mean.c_str(),
                 e.has_error() ? significant_text(e.std_error, 2).c_str() : "? (too few rows)",
                 e.has_error() && e.drift ? "  (drifting)" : "");
  }
  if (!any)
    std::fprintf(stderr, "steady state: no row at strain >= analysis.discard_strain (%s)\n",
                 significant_text(spec.discard_strain).c_str());
}

int error_exit(const Error& e, int code) {
  std::fprintf(stderr, "error: %s%s%s\n", e.field.c_str(), e.field.empty() ? "" : ": ", e.reason.c_str());
  return code;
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
  int threads = 1;
  app.add_option("--threads", threads,
                 "threads for this one run (its preconditioner solves and sparse products; "
                 "results do not depend on it)")
      ->type_name("K")
      ->capture_default_str()
      ->check(CLI::Range(1, kMaxEngineThreads));
  app.footer(spec_summary());
  if (const std::optional<int> rc = parse_command_line(app, args)) return *rc;
  const Result<RunSpec> parsed = load_run_spec_file(spec_file);
  if (!parsed.ok()) return error_exit(parsed.error(), kExitUsage);
  const RunSpec& spec = *parsed;
  const GenerateParams& g = spec.configuration.generate;
  if (spec.configuration.kind == ConfigurationSource::Kind::Generate)
    std::fprintf(stderr, "generating %d particles (phi %.6g, size ratio %.6g, seed %llu)\n", g.particles,
                 g.phi, g.size_ratio, static_cast<unsigned long long>(g.seed));
  ForegroundHost host;
  driver::RunOptions o;
  o.snapshot_dir = out_dir;  // snapshots.h5 beside timeseries.csv
  o.code_version = build::kCodeVersion;
  o.executor = "lfdem run";
  o.threads = threads;
  driver::RunDriver run(spec, host, o);
  if (Status s = run.prepare(); !s.ok())
    return error_exit(s.error(), s.error().code == ErrorCode::kInvalidArgument ? kExitUsage : kExitFailed);
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) return error_exit(Error::io("cannot create " + out_dir + ": " + ec.message()), kExitFailed);
  const std::string spec_path = (fs::path(out_dir) / "spec.json").string();
  if (!(std::ofstream(spec_path) << spec.canonical.dump(2) << '\n'))
    return error_exit(Error::io("cannot write " + spec_path), kExitFailed);
  const std::string csv_path = (fs::path(out_dir) / "timeseries.csv").string();
  std::ofstream csv(csv_path);
  if (!csv) return error_exit(Error::io("cannot write " + csv_path), kExitFailed);
  run.add_writer(driver::make_csv_writer(csv, csv_path));
  auto keeper = std::make_unique<RowKeeper>();
  const RowKeeper& kept = *keeper;
  run.add_writer(std::move(keeper));
  for (const std::string& w : spec_warnings(spec)) std::fprintf(stderr, "warning: %s\n", w.c_str());
  const auto wall_start = std::chrono::steady_clock::now();
  std::fprintf(stderr, "running to strain %.6g", spec.strain);
  if (spec.until)
    std::fprintf(stderr, ", then until the relative error of eta_r is <= %.3g (at most strain %.6g)",
                 spec.until->rel_error, spec.until->max_strain);
  std::fprintf(stderr, " (spec %s), writing %s\n", spec_hash(spec).c_str(), csv_path.c_str());

  ProgressPrinter printer([&run] { return run.live_progress(); }, spec.run.target_strain);
  host.printer = &printer;
  std::thread reporter([&printer] { printer.report_until_done(std::chrono::seconds(2)); });
  const driver::RunOutcome out = run.run();
  printer.finish();
  reporter.join();
  printer.print_final();
  if (out.end != driver::RunEnd::kCompleted) return error_exit(out.error, kExitFailed);
  print_summary(spec, kept.kept_rows,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count());
  if (spec.until) {
    const analysis::SteadyEstimate e = run.stop_tracker().estimate();
    std::fprintf(stderr,
                 "stopped: %s at strain %.6g (eta_r %.6g +- %.3g, relative error %.3g, plateau %s; "
                 "until.rel_error %.3g)\n",
                 analysis::stop_decision_name(out.decision), out.strain, e.mean, e.std_error,
                 e.relative_error(), e.plateau ? "yes" : "no", spec.until->rel_error);
  }
  return kExitOk;
}

}  // namespace lfdem::cli
