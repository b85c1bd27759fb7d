// The run driver (run_driver.hpp).
#include "lfdem/driver/run_driver.hpp"

#include <cmath>
#include <limits>

#include "lfdem/driver/store_errors.hpp"
#include "lfdem/store/checkpoint.hpp"

namespace lfdem::driver {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

}  // namespace

double next_checkpoint_strain(double strain, double every) {
  // The 1e-9 keeps a strain that landed on a multiple (up to rounding) from being due again.
  return (std::floor(strain / every + 1e-9) + 1) * every;
}

RunDriver::RunDriver(const RunSpec& spec, RunHost& host, RunOptions options)
    : spec_(spec), host_(host), o_(std::move(options)), stop_(spec.stop_rule()) {
  every_ = spec.checkpoint_every_strain > 0 ? spec.checkpoint_every_strain
                                            : std::numeric_limits<double>::infinity();
  target_ = o_.target_strain > 0 ? o_.target_strain : spec.run.target_strain;
}

RunDriver::~RunDriver() = default;

void RunDriver::add_writer(std::unique_ptr<OutputWriter> writer) {
  writers_.push_back(std::move(writer));
}

LiveProgress RunDriver::live_progress() const { return sim_ ? sim_->live_progress() : LiveProgress{}; }

bool RunDriver::engine_should_stop() {
  const StopKind k = host_.stop_requested();
  if (k == StopKind::kNone) {
    stop_pending_ = false;
    return false;
  }
  if (k == StopKind::kCancel) {
    interrupted_by_ = k;
    return true;
  }
  // Pause or shutdown: let the output point in progress finish if it does so soon.
  if (!stop_pending_) {
    stop_pending_ = true;
    stop_seen_ = Clock::now();
  }
  if (seconds_since(stop_seen_) < o_.stop_grace_seconds) return false;
  interrupted_by_ = k;
  return true;
}

Status RunDriver::prepare() {
  RunConfig cfg = spec_.run;
  cfg.target_strain = target_;
  cfg.execution.threads = o_.threads;
  const StopRequest stop = [this] { return engine_should_stop(); };
  Result<store::CheckpointSearch> found = host_.find_checkpoint();
  if (!found.ok()) return found.error();
  for (const auto& s : found->skipped)
    host_.log("skipping checkpoint " + s.record.file + ": " + s.why.to_string());
  Result<std::unique_ptr<Simulation>> made = Error::internal("no initial state");
  if (found->record) {
    resume_state_ = found->data->state;
    made = Simulation::create(cfg, resume_state_);
    resumed_rows_ = resume_state_.output_index;
    resumed_from_ = found->record->strain;
    last_checkpoint_strain_ = found->record->strain;
    last_checkpoint_file_ = found->record->file;
  } else if (spec_.configuration.kind == ConfigurationSource::Kind::FromJob) {
    Result<EngineState> parent = host_.parent_state(spec_.configuration);
    if (!parent.ok()) return parent.error();
    made = Simulation::create(cfg, restart_from(*parent, cfg.seed));
  } else {
    Result<Configuration> conf = build_configuration(spec_, stop);
    if (!conf.ok()) {
      if (interrupted_by_ != StopKind::kNone)
        return Error::interrupted("stopped while generating the configuration");
      return conf.error();
    }
    made = Simulation::create(cfg, *conf);
  }
  if (!made.ok()) return made.error();
  sim_ = std::move(made).value();
  sim_->set_stop_request(stop);
  if (resumed()) host_.log("resumed from " + last_checkpoint_file_);
  return {};
}

Status RunDriver::write_row(const Sample& row) {
  for (auto& w : writers_)
    if (Status s = w->write(row, *sim_); !s.ok()) return s;
  ++rows_written_;
  last_ = row;
  have_last_ = true;
  stop_.add(row.strain, row.eta_r);
  return {};
}

Status RunDriver::start_rows() {
  OutputWriter& record = *writers_.front();
  for (auto& w : writers_)
    if (Status s = w->rewind(resumed_rows_, last_checkpoint_strain_); !s.ok()) return s;
  if (resumed()) {
    // Keep exactly the rows the checkpointed engine had emitted (strain-0 row included);
    // counting rows avoids comparing strains as floating-point numbers.
    if (record.rows() != resumed_rows_)
      return Error::io("the results hold " + std::to_string(record.rows()) + " rows but checkpoint " +
                       last_checkpoint_file_ + " follows " + std::to_string(resumed_rows_) +
                       ": refusing to resume with a gap");
    // The rule sees every row the run has, not only those after the checkpoint.
    Result<std::vector<Sample>> kept = record.rows_kept();
    if (!kept.ok()) return kept.error();
    std::vector<double> strain, eta;
    for (const Sample& s : *kept) {
      strain.push_back(s.strain);
      eta.push_back(s.eta_r);
    }
    stop_.restore(std::move(strain), std::move(eta));
    if (!kept->empty()) {
      last_ = kept->back();
      have_last_ = true;
    }
    return {};
  }
  Sample row;
  if (Status s = sim_->sample_now(row); !s.ok()) return s;
  return write_row(row);
}

bool RunDriver::checkpoint() {
  if (o_.checkpoint_dir.empty()) return true;
  if (std::fabs(sim_->strain() - last_checkpoint_strain_) < 1e-12) return true;
  Provenance p = provenance_;
  p.finished_at = utc_now();  // a checkpoint's: when it was written
  auto w = store::write_checkpoint(*o_.env, o_.checkpoint_dir, sim_->export_state(), o_.spec_text,
                                   o_.code_version, p.attributes());
  if (!w.ok()) {
    host_.log("checkpoint failed: " + w.status().to_string());
    return false;
  }
  if (Status s = host_.record_checkpoint(*w); !s.ok()) {
    host_.log("checkpoint " + w->file + " not recorded: " + s.message());
    return false;
  }
  last_checkpoint_strain_ = w->strain;
  last_checkpoint_file_ = w->file;
  return true;
}

void RunDriver::report(bool force) {
  const double elapsed = seconds_since(started_);
  RunProgress p;
  p.strain = sim_->strain();
  p.target_strain = target_;
  if (have_last_) p.eta_r = last_.eta_r;
  p.wall_seconds = o_.previous_wall_seconds + elapsed;
  if (elapsed > 0) {
    p.steps_per_second = have_last_ ? (last_.steps - start_steps_) / elapsed : 0;
    p.strain_per_second = (p.strain - start_strain_) / elapsed;
  }
  p.rows = writers_.front()->rows();
  p.rows_written = rows_written_;
  p.checkpoint = last_checkpoint_file_;
  host_.progress(p, force);
}

RunOutcome RunDriver::finish(RunEnd end, std::string reason) {
  RunOutcome out;
  out.end = end;
  out.reason = std::move(reason);
  out.decision = stop_.decision();
  out.strain = sim_ ? sim_->strain() : 0;
  return out;
}

RunOutcome RunDriver::failed(Error e) {
  RunOutcome out = finish(RunEnd::kFailed, e.message());
  out.error = std::move(e);
  return out;
}

Status RunDriver::stamp_writers() {
  for (auto& w : writers_)
    if (Status s = w->stamp(provenance_); !s.ok()) return s;
  return {};
}

RunOutcome RunDriver::run() {
  started_ = Clock::now();
  if (!sim_) return failed(Error::internal("run() before a successful prepare()"));
  if (writers_.empty()) return failed(Error::internal("a run needs its series of record"));
  provenance_ = Provenance{o_.code_version, o_.job_id, spec_hash(spec_), host_name(),
                           o_.executor, utc_now(), ""};
  if (!o_.snapshot_dir.empty()) {
    std::string note;
    auto env = o_.env ? o_.env : store::make_posix_env();
    store::FileAttributes attributes{
        {"spec", o_.spec_text.empty() ? spec_.canonical.dump() : o_.spec_text}};
    for (auto& a : provenance_.attributes()) attributes.push_back(std::move(a));
    auto snapshots = open_snapshot_writer(env, o_.snapshot_dir, spec_, attributes, &note);
    if (!snapshots.ok()) return failed(snapshots.error());
    if (!note.empty()) host_.log("snapshots repaired: " + note);
    if (*snapshots) writers_.push_back(std::move(snapshots).value());
    o_.snapshot_dir.clear();  // once per driver
  }
  if (Status s = start_rows(); !s.ok()) return failed(s.error());
  if (Status s = stamp_writers(); !s.ok()) return failed(s.error());
  start_strain_ = sim_->strain();
  start_steps_ = have_last_ ? last_.steps : 0;
  next_checkpoint_ = next_checkpoint_strain(start_strain_, every_);
  report(true);
  while (stop_.decision() == analysis::StopDecision::kContinue && !sim_->finished()) {
    const StopKind asked = host_.stop_requested();
    if (asked == StopKind::kCancel) return finish(RunEnd::kCancelled);
    if (asked == StopKind::kPause || asked == StopKind::kShutdown) {
      checkpoint();
      report(true);  // a queued job then shows the strain it will resume from
      return finish(asked == StopKind::kPause ? RunEnd::kPaused : RunEnd::kStopped);
    }
    Sample row;
    if (Status s = sim_->advance(row); !s.ok()) {
      if (s.error().code != ErrorCode::kInterrupted) return failed(s.error());
      // Between output points: nothing of this interval is kept (resume from the last checkpoint).
      host_.log("interrupted: " + s.message());
      if (interrupted_by_ == StopKind::kCancel) return finish(RunEnd::kCancelled);
      return finish(interrupted_by_ == StopKind::kPause ? RunEnd::kPaused : RunEnd::kStopped,
                    "interrupted between output points");
    }
    if (Status s = write_row(row); !s.ok()) return failed(s.error());
    if (row.strain >= next_checkpoint_ - 1e-9) {
      checkpoint();
      next_checkpoint_ = next_checkpoint_strain(row.strain, every_);
    }
    report(false);
  }
  // The last checkpoint lets an extend (or a from_job run) continue from the end.
  if (!checkpoint() && !o_.checkpoint_dir.empty())
    return failed(Error::io("the final checkpoint failed"));
  provenance_.finished_at = utc_now();
  if (Status s = stamp_writers(); !s.ok()) return failed(s.error());
  for (auto& w : writers_)
    if (Status s = w->close(); !s.ok()) return failed(s.error());
  report(true);
  return finish(RunEnd::kCompleted, analysis::stop_decision_name(stop_.decision()));
}

}  // namespace lfdem::driver
