// A study's runs from its sweep (study_runs.hpp).
#include "studies/study_runs.hpp"

#include <cmath>
#include <set>

namespace lfdem::server {

using nlohmann::json;

namespace {

double number_in(const json& values, const char* path) {
  return values.is_object() && values.contains(path) && values[path].is_number()
             ? values[path].get<double>()
             : analysis::StudyRun::kNaN;
}

}  // namespace

Outcome<JammingStudyRequest> stored_study_request(const store::Study& study,
                                                  const SubmissionCheck& check) {
  const json body = json::parse(study.request, nullptr, false);
  auto r = jamming_study_from_body(body, check);
  if (!r.ok()) {
    Problem p = r.problem();
    p.detail = "study " + study.id + "'s stored request no longer parses: " + p.detail;
    return p;
  }
  return r;
}

Outcome<StudyRuns> study_runs(const JobService& jobs, const store::Sweep& sweep,
                              const JammingStudyRequest& r) {
  StudyRuns out;
  std::set<std::string> counted;
  for (const store::SweepPoint& p : sweep.points) {
    auto job = jobs.store().get(p.job_id);
    if (!job.ok()) return problem_from(job.status());
    const double hours = job->progress.wall_seconds / 3600.0;
    if (counted.insert(p.job_id).second) out.core_hours += hours;
    const json values = json::parse(p.values, nullptr, false);
    const int regime = study_regime_of(r, number_in(values, kStudyStressPath));
    const double phi = number_in(values, kStudyPhiPath);
    if (regime < 0 || !std::isfinite(phi)) continue;  // a point a user added by hand
    analysis::StudyRun run;
    run.regime = regime;
    run.phi = phi;
    run.strain = job->progress.target_strain;
    run.core_hours = hours;
    const store::JobState st = job->state;
    if (!store::is_closed(st)) {
      run.pending = true;
    } else if (st != store::JobState::kCompleted) {
      run.jammed = true;
    } else {
      auto result = jobs.result(p.job_id);
      if (!result.ok()) return result.problem();
      const json q = result->value("quantities", json::object());
      const json eta = q.is_object() && q.contains("eta_r") ? q["eta_r"] : json();
      if (eta.is_object() && eta.value("mean", json()).is_number() &&
          eta.value("std_error", json()).is_number()) {
        run.eta_r = eta["mean"].get<double>();
        run.eta_r_se = eta["std_error"].get<double>();
      }
      run.jammed = !(std::isfinite(run.eta_r) && std::isfinite(run.eta_r_se) && run.eta_r_se > 0);
    }
    out.runs.push_back(run);
    out.point.push_back(p.index);
    out.job_id.push_back(p.job_id);
    out.replica.push_back(p.replica);
  }
  return out;
}

}  // namespace lfdem::server
