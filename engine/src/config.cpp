// Validation of the typed run configuration and generator parameters.
//
// Every message starts with the field's path in the run spec (issue 2), so that the JSON layer
// and the lfdem command can report "model.kn must be >= 0" without knowing which struct member
// the rule came from. Comparisons are written as !(x > 0) rather than x <= 0 so that NaN fails
// every rule instead of slipping through.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "lfdem/config.hpp"
#include "lfdem/configuration.hpp"

namespace lfdem {
namespace {

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// Each check returns an empty string on success; the first failure wins.
std::string require_positive(const std::string& field, double v) {
  if (!(v > 0) || !std::isfinite(v)) return field + " must be > 0 (got " + fmt(v) + ")";
  return {};
}

std::string require_non_negative(const std::string& field, double v) {
  if (!(v >= 0) || !std::isfinite(v)) return field + " must be >= 0 (got " + fmt(v) + ")";
  return {};
}

std::string validate_model(const ModelParams& m) {
  std::string e;
  if (!(e = require_non_negative("model.friction", m.friction)).empty()) return e;
  if (!(e = require_non_negative("model.debye_length", m.debye_length)).empty()) return e;
  if (!(e = require_non_negative("model.repulsion_amplitude", m.repulsion_amplitude)).empty())
    return e;
  if (m.lubrication != LubricationModel::None && m.lubrication != LubricationModel::Normal &&
      m.lubrication != LubricationModel::Tangential)
    return "model.lubrication must be one of none, normal, tangential";
  if (!(e = require_positive("model.lub_regularization", m.lub_regularization)).empty()) return e;
  if (!(e = require_positive("model.lub_max_gap", m.lub_max_gap)).empty()) return e;
  if (!(e = require_non_negative("model.kn", m.kn)).empty()) return e;
  if (!(e = require_non_negative("model.kt", m.kt)).empty()) return e;
  if (!(e = require_non_negative("model.contact_relaxation_time", m.contact_relaxation_time))
           .empty())
    return e;
  if (!(e = require_positive("model.drag", m.drag)).empty()) return e;
  if (m.rotlet_stress != RotletStressCoefficient::YM &&
      m.rotlet_stress != RotletStressCoefficient::YH)
    return "model.rotlet_stress must be one of YM, YH";
  return {};
}

std::string validate_control(const ControlParams& c) {
  switch (c.mode) {
    case ControlMode::Stress:
      return require_positive("control.stress", c.value);
    case ControlMode::Rate:
      return require_positive("control.rate", c.value);
  }
  return "control must be one of stress, rate";
}

std::string validate_integrator(const IntegratorParams& p) {
  std::string e;
  if (p.scheme != IntegrationScheme::PredictorCorrector && p.scheme != IntegrationScheme::Euler)
    return "integrator.scheme must be one of predictor_corrector, euler";
  if (!(e = require_positive("integrator.disp_max", p.disp_max)).empty()) return e;
  if (!(e = require_non_negative("integrator.fixed_dt", p.fixed_dt)).empty()) return e;
  if (!(e = require_positive("integrator.initial_dt", p.initial_dt)).empty()) return e;
  return {};
}

std::string validate_solver(const SolverParams& p) {
  // The documented accuracy contract: a reused-factor solve is never looser than 1e-10.
  if (!(p.cg_tolerance > 0 && p.cg_tolerance <= 1e-10))
    return "solver.cg_tolerance must be in (0, 1e-10] (got " + fmt(p.cg_tolerance) + ")";
  if (p.refactor_iterations < 1)
    return "solver.refactor_iterations must be >= 1 (got " + std::to_string(p.refactor_iterations) + ")";
  if (p.max_cg_iterations < p.refactor_iterations)
    return "solver.max_cg_iterations must be >= solver.refactor_iterations (got " +
           std::to_string(p.max_cg_iterations) + ")";
  return require_non_negative("solver.pattern_skin", p.pattern_skin);
}

}  // namespace

std::string validate(const RunConfig& cfg) {
  std::string e;
  if (!(e = validate_model(cfg.model)).empty()) return e;
  if (!(e = validate_control(cfg.control)).empty()) return e;
  if (!(e = validate_integrator(cfg.integrator)).empty()) return e;
  if (!(e = validate_solver(cfg.solver)).empty()) return e;
  if (!(e = require_positive("output.every_strain", cfg.output.every_strain)).empty()) return e;
  if (!(e = require_positive("strain", cfg.target_strain)).empty()) return e;
  return {};
}

std::string validate(const GenerateParams& p) {
  const std::string g = "configuration.generate.";
  // The upper bound keeps a mistyped count from allocating gigabytes before anything runs.
  constexpr int kMaxParticles = 1000000;
  if (p.particles < 2 || p.particles > kMaxParticles)
    return g + "particles must be in [2, " + std::to_string(kMaxParticles) + "] (got " +
           std::to_string(p.particles) + ")";
  // 0.74 is the densest packing of equal spheres; the generator could never relax above it.
  if (!(p.phi > 0 && p.phi < 0.74)) return g + "phi must be in (0, 0.74) (got " + fmt(p.phi) + ")";
  if (!(p.size_ratio >= 1) || !std::isfinite(p.size_ratio))
    return g + "size_ratio must be >= 1 (got " + fmt(p.size_ratio) + ")";
  if (!(p.large_fraction >= 0 && p.large_fraction <= 1))
    return g + "large_fraction must be in [0, 1] (got " + fmt(p.large_fraction) + ")";
  // The minimum-image convention only finds every contact if no particle can touch its own
  // image, i.e. when the box is wider than two of the largest diameters.
  const SpeciesCounts counts = species_counts(p);
  const double largest_radius = counts.large > 0 ? p.size_ratio : 1.0;
  if (!(counts.box_side > 4 * largest_radius))
    return g + "particles is too small for this phi and size_ratio: the box side " +
           fmt(counts.box_side) + " must exceed two largest diameters (" +
           fmt(4 * largest_radius) + ")";
  return {};
}

double default_kn(const ControlParams& control) {
  // Stress scale of the run; under rate control eta_r ~ 100 turns the rate into a stress.
  const double s = control.mode == ControlMode::Stress ? control.value : 100 * control.value;
  // Overlaps grow as sigma/kn: the validation runs (validation/) measured a largest overlap of
  // about 9 sigma/kn of the pair's mean radius, so 500 sigma keeps it near 2 %.
  return std::max(2000.0, 500 * s);
}

}  // namespace lfdem
