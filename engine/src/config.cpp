// Validation of the typed run configuration and generator parameters.
//
// Every rule names the field's path in the run spec (issue 2) and gives a FieldError value, so
// that the JSON layer and the lfdem command can report "model.kn must be >= 0" without knowing
// which struct member the rule came from. Comparisons are written as !(x > 0) rather than
// x <= 0 so that NaN fails every rule instead of slipping through. The limits are in config.hpp.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <string>

#include "lfdem/config.hpp"
#include "lfdem/configuration.hpp"

namespace lfdem {
namespace {

using Check = std::optional<FieldError>;

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

Check error(const std::string& field, const std::string& reason) {
  return FieldError{field, reason};
}

// Each check returns nothing on success; the first failure wins.
Check require_positive(const std::string& field, double v) {
  if (!(v > 0) || !std::isfinite(v)) return error(field, "must be > 0 (got " + fmt(v) + ")");
  return {};
}

Check require_non_negative(const std::string& field, double v) {
  if (!(v >= 0) || !std::isfinite(v)) return error(field, "must be >= 0 (got " + fmt(v) + ")");
  return {};
}

Check validate_model(const ModelParams& m) {
  for (const auto& [field, v] : {std::pair<const char*, double>{"model.friction", m.friction},
                                 {"model.debye_length", m.debye_length},
                                 {"model.repulsion_amplitude", m.repulsion_amplitude}})
    if (Check e = require_non_negative(field, v)) return e;
  if (m.lubrication != LubricationModel::None && m.lubrication != LubricationModel::Normal &&
      m.lubrication != LubricationModel::Tangential)
    return error("model.lubrication", "must be one of none, normal, tangential");
  if (Check e = require_positive("model.lub_regularization", m.lub_regularization)) return e;
  if (Check e = require_positive("model.lub_max_gap", m.lub_max_gap)) return e;
  if (Check e = require_non_negative("model.kn", m.kn)) return e;
  if (Check e = require_non_negative("model.kt", m.kt)) return e;
  if (Check e = require_non_negative("model.contact_relaxation_time", m.contact_relaxation_time))
    return e;
  if (Check e = require_positive("model.drag", m.drag)) return e;
  if (m.rotlet_stress != RotletStressCoefficient::YM &&
      m.rotlet_stress != RotletStressCoefficient::YH)
    return error("model.rotlet_stress", "must be one of YM, YH");
  return {};
}

Check validate_control(const ControlParams& c) {
  const char* field = c.mode == ControlMode::Stress ? "control.stress"
                      : c.mode == ControlMode::Rate ? "control.rate"
                                                    : nullptr;
  if (!field) return error("control", "must be one of stress, rate");
  if (Check e = require_positive(field, c.value)) return e;
  // The range where a run advances (config.hpp says why).
  if (!(c.value >= kMinControlValue && c.value <= kMaxControlValue))
    return error(field, "must be in [" + fmt(kMinControlValue) + ", " + fmt(kMaxControlValue) +
                            "]: outside it a run cannot progress (got " + fmt(c.value) + ")");
  return {};
}

Check validate_integrator(const IntegratorParams& p) {
  if (p.scheme != IntegrationScheme::PredictorCorrector && p.scheme != IntegrationScheme::Euler)
    return error("integrator.scheme", "must be one of predictor_corrector, euler");
  if (Check e = require_positive("integrator.disp_max", p.disp_max)) return e;
  if (Check e = require_non_negative("integrator.fixed_dt", p.fixed_dt)) return e;
  // 0 selects the adaptive step; a fixed one must be a step the engine can take.
  if (p.fixed_dt > 0 && !(p.fixed_dt >= kMinFixedDt && p.fixed_dt <= kMaxFixedDt))
    return error("integrator.fixed_dt", "must be in [" + fmt(kMinFixedDt) + ", " +
                                            fmt(kMaxFixedDt) + "] (got " + fmt(p.fixed_dt) + ")");
  if (Check e = require_positive("integrator.initial_dt", p.initial_dt)) return e;
  return {};
}

Check validate_solver(const SolverParams& p) {
  // The documented accuracy contract: a reused-factor solve is never looser than 1e-10.
  if (!(p.cg_tolerance > 0 && p.cg_tolerance <= 1e-10))
    return error("solver.cg_tolerance", "must be in (0, 1e-10] (got " + fmt(p.cg_tolerance) + ")");
  if (p.refactor_iterations < 1)
    return error("solver.refactor_iterations",
                 "must be >= 1 (got " + std::to_string(p.refactor_iterations) + ")");
  if (p.max_cg_iterations < p.refactor_iterations)
    return error("solver.max_cg_iterations", "must be >= solver.refactor_iterations (got " +
                                                 std::to_string(p.max_cg_iterations) + ")");
  if (Check e = require_non_negative("solver.factor_speed_ratio", p.factor_speed_ratio)) return e;
  return require_non_negative("solver.pattern_skin", p.pattern_skin);
}

// The length of the run and its output interval: a run must end, and write a bounded number
// of rows whose strains the engine can tell apart.
Check validate_length(const RunConfig& cfg) {
  if (Check e = require_positive("strain", cfg.target_strain)) return e;
  if (!(cfg.target_strain <= kMaxStrain))
    return error("strain", "must be <= " + fmt(kMaxStrain) + " (got " + fmt(cfg.target_strain) + ")");
  const double every = cfg.output.every_strain;
  if (Check e = require_positive("output.every_strain", every)) return e;
  const double least = std::max(kMinOutputInterval, cfg.target_strain / kMaxRowsPerRun);
  if (!(every >= least))
    return error("output.every_strain",
                 "must be >= " + fmt(least) + ": at least " + fmt(kMinOutputInterval) +
                     ", and a run of strain " + fmt(cfg.target_strain) + " writes at most " +
                     fmt(kMaxRowsPerRun) + " rows (got " + fmt(every) + ")");
  return {};
}

}  // namespace

long long max_particles() {
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page_size = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page_size <= 0) return kMaxParticlesCeiling;
  const long double bytes = static_cast<long double>(pages) * page_size;
  const long double fits = bytes / kBytesPerParticle;
  return fits < kMaxParticlesCeiling ? static_cast<long long>(fits) : kMaxParticlesCeiling;
}

std::optional<FieldError> check_particle_count(const std::string& field, long long n) {
  const long long most = max_particles();
  if (n >= 2 && n <= most) return {};
  std::string why = "must be in [2, " + std::to_string(most) + "] (got " + std::to_string(n) + ")";
  if (most < kMaxParticlesCeiling)
    why += ": " + std::to_string(most) + " particles of about " +
           std::to_string(kBytesPerParticle / 1024) + " KiB each fill this machine's memory";
  return FieldError{field, why};
}

std::optional<FieldError> check(const RunConfig& cfg) {
  if (Check e = validate_model(cfg.model)) return e;
  if (Check e = validate_control(cfg.control)) return e;
  if (Check e = validate_integrator(cfg.integrator)) return e;
  if (Check e = validate_solver(cfg.solver)) return e;
  return validate_length(cfg);
}

std::optional<FieldError> check(const GenerateParams& p) {
  const std::string g = "configuration.generate.";
  // The upper bound keeps a mistyped count from allocating more than the machine holds.
  if (Check e = check_particle_count(g + "particles", p.particles)) return e;
  // 0.74 is the densest packing of equal spheres; the generator could never relax above it.
  if (!(p.phi > 0 && p.phi < 0.74)) return error(g + "phi", "must be in (0, 0.74) (got " + fmt(p.phi) + ")");
  if (!(p.size_ratio >= 1) || !std::isfinite(p.size_ratio))
    return error(g + "size_ratio", "must be >= 1 (got " + fmt(p.size_ratio) + ")");
  if (!(p.large_fraction >= 0 && p.large_fraction <= 1))
    return error(g + "large_fraction", "must be in [0, 1] (got " + fmt(p.large_fraction) + ")");
  // The minimum-image convention only finds every contact if no particle can touch its own
  // image, i.e. when the box is wider than two of the largest diameters.
  const SpeciesCounts counts = species_counts(p);
  const double largest_radius = counts.large > 0 ? p.size_ratio : 1.0;
  if (!(counts.box_side > 4 * largest_radius))
    return error(g + "particles", "is too small for this phi and size_ratio: the box side " +
                                      fmt(counts.box_side) + " must exceed two largest diameters (" +
                                      fmt(4 * largest_radius) + ")");
  return {};
}

std::string validate(const RunConfig& cfg) {
  const auto e = check(cfg);
  return e ? e->message() : std::string();
}

std::string validate(const GenerateParams& p) {
  const auto e = check(p);
  return e ? e->message() : std::string();
}

double default_kn(const ControlParams& control) {
  // Stress scale of the run; under rate control eta_r ~ 100 turns the rate into a stress.
  const double s = control.mode == ControlMode::Stress ? control.value : 100 * control.value;
  // Overlaps grow as sigma/kn: the validation runs (validation/) measured a largest overlap of
  // about 9 sigma/kn of the pair's mean radius, so 500 sigma keeps it near 2 %.
  return std::max(2000.0, 500 * s);
}

}  // namespace lfdem
