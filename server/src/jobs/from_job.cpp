// Finding and checking the state a from_job run starts from (from_job.hpp).
#include "lfdem/server/from_job.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "lfdem/driver/staged_parent.hpp"
#include "lfdem/server/job_service.hpp"
#include "lfdem/server/spec_bridge.hpp"
#include "lfdem/store/checkpoint.hpp"
#include "lfdem/store/layout.hpp"

namespace lfdem::server {
namespace {

constexpr const char* kField = "configuration.from_job";

std::string strain_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", s);
  return buf;
}

// "configuration.from_job names j-000004, which is running, not completed".
Problem about_parent(const std::string& parent, const std::string& what) {
  return Problem::bad_request(std::string(kField) + " names " + parent + ", " + what, kField);
}

bool same_strain(double a, double b) { return std::fabs(a - b) <= 1e-9 * std::max(1.0, std::fabs(b)); }

// The radii the parent's spec describes, following from_job links back to a generated or file
// configuration (a chain such as a stress ramp keeps its particles all along).
Outcome<std::vector<double>> described_radii(store::JobStore& store, const std::string& parent) {
  std::set<std::string> seen;
  std::string id = parent;
  for (;;) {
    if (!seen.insert(id).second)
      return about_parent(parent, "whose from_job links loop back to " + id);
    auto job = store.get(id);
    if (!job.ok()) {
      if (job.status().code() != store::ErrorCode::kNotFound) return problem_from(job.status());
      return about_parent(parent, "whose ancestor " + id + " does not exist");
    }
    auto src = particle_source(job->spec);
    if (!src.ok())
      return about_parent(parent, "whose configuration cannot be checked: " +
                                      (id == parent ? "" : "(ancestor " + id + ") ") +
                                      src.problem().detail);
    if (!src->from_job) return std::move(src->radii);
    id = *src->from_job;
  }
}

}  // namespace

std::string radii_mismatch(const EngineState& state, const std::vector<double>& radii) {
  if (state.radii.size() != radii.size())
    return "holds " + std::to_string(state.radii.size()) + " particles where its spec describes " +
           std::to_string(radii.size());
  for (std::size_t i = 0; i < radii.size(); ++i) {
    const double a = state.radii[i], b = radii[i];
    if (!(std::fabs(a - b) <= 1e-12 * std::max(1.0, std::fabs(b))))
      return "gives particle " + std::to_string(i) + " radius " + strain_text(a) +
             " where its spec describes " + strain_text(b);
  }
  return {};
}

Outcome<ParentState> load_parent_state(store::JobStore& store, store::Env& env,
                                       const std::string& data_dir, const std::string& parent_id,
                                       std::optional<double> from_strain, bool require_completed) {
  auto job = store.get(parent_id);
  if (!job.ok()) {
    if (job.status().code() != store::ErrorCode::kNotFound) return problem_from(job.status());
    return about_parent(parent_id, "which does not exist");
  }
  if (require_completed && job->state != store::JobState::kCompleted)
    return about_parent(parent_id, std::string("which is ") + store::job_state_name(job->state) +
                                       ", not completed");
  const double strain = from_strain.value_or(job->progress.strain);
  const store::CheckpointRecord* record = nullptr;
  for (const auto& c : job->checkpoints)
    if (same_strain(c.strain, strain)) record = &c;
  if (!record) {
    if (!from_strain)
      return about_parent(parent_id, "which has no checkpoint at its final strain " + strain_text(strain));
    std::string have;
    for (const auto& c : job->checkpoints) have += (have.empty() ? "" : ", ") + strain_text(c.strain);
    return Problem::bad_request("configuration.from_strain: job " + parent_id +
                                    " has no checkpoint at strain " + strain_text(strain) +
                                    " (it has: " + (have.empty() ? "none" : have) + ")",
                                "configuration.from_strain");
  }
  const std::string path = store::join_path(store::job_dir(data_dir, parent_id), record->file);
  auto data = store::read_checkpoint(env, path, record->checksum);
  if (!data.ok())
    return about_parent(parent_id, "whose checkpoint " + record->file + " does not validate: " +
                                       data.status().to_string());
  auto radii = described_radii(store, parent_id);
  if (!radii.ok()) return radii.problem();
  if (const std::string why = radii_mismatch(data->state, radii.value()); !why.empty())
    return about_parent(parent_id, "whose checkpoint " + record->file + " " + why);
  ParentState out;
  out.job_id = parent_id;
  out.strain = record->strain;
  out.file = record->file;
  out.state = std::move(data->state);
  return out;
}

std::string stage_parent_for_worker(store::JobStore& store, store::Env& env,
                                    const std::string& data_dir, const store::Job& job,
                                    const std::string& code_version) {
  if (!job.checkpoints.empty()) return {};  // it resumes from its own
  auto spec = parse_stored_spec(job.spec);
  if (!spec.ok()) return spec.problem().detail;
  const ConfigurationSource& src = spec->configuration;
  if (src.kind != ConfigurationSource::Kind::FromJob) return {};
  auto parent = load_parent_state(store, env, data_dir, src.from_job, src.from_strain,
                                  /*require_completed=*/false);
  if (!parent.ok()) return parent.problem().detail;
  Status s = driver::stage_parent_state(env, store::job_dir(data_dir, job.id), parent->state,
                                        job.spec, code_version);
  return s.ok() ? std::string() : s.message();
}

}  // namespace lfdem::server
