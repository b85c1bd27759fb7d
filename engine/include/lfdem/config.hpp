// Typed configuration of one LF-DEM run. Plain data, defaults at the declarations.
//
// Units are the repulsion units of the model spec (§1): lengths in a_s (small radius),
// forces in F_R*, stiffnesses in F_R*/a_s, stress in sigma0 = F_R*/(6 pi a_s^2),
// rate in gamma0_dot, time in t0 = 1/gamma0_dot. Internally 6 pi eta0 = 1.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace lfdem {

enum class LubricationModel { None, Normal, Tangential };
enum class IntegrationScheme { PredictorCorrector, Euler };
enum class ControlMode { Stress, Rate };
// Coefficient used for the Omega' term of the GU stresslet (spec §8 DISAGREE):
// Y^M gives parity with the reference code, Y^H follows Jeffrey.
enum class RotletStressCoefficient { YM, YH };

struct ModelParams {
  double friction = 1.0;            // Coulomb coefficient mu (static = dynamic), >= 0
  double debye_length = 0.05;       // repulsion decay length lambda_D in a_s; 0 switches repulsion off
  double repulsion_amplitude = 1.0; // F_R* in repulsion units (1 by definition); 0 switches it off
  LubricationModel lubrication = LubricationModel::Tangential;
  double lub_regularization = 1e-3;  // epsilon: L = 1/(xi + epsilon)
  double lub_max_gap = 0.5;          // reduced cut-off gap g of the pair range
  double kn = 2000;                  // normal stiffness, F_R*/a_s
  double kt = 1000;                  // tangential stiffness, F_R*/a_s
  double contact_relaxation_time = 1e-3;  // tau_n in t0; dashpot beta_n = 4 kn tau_n
  double drag = 1.0;                 // single-particle drag coefficient sd (1 = Stokes)
  RotletStressCoefficient rotlet_stress = RotletStressCoefficient::YM;
};

struct ControlParams {
  ControlMode mode = ControlMode::Stress;
  double value = 1.0;  // sigma/sigma0 (stress control) or gamma_dot/gamma0_dot (rate control)
};

struct IntegratorParams {
  IntegrationScheme scheme = IntegrationScheme::PredictorCorrector;
  double disp_max = 1e-3;  // adaptive step: largest non-affine displacement per step, a_s
  double fixed_dt = 0.0;   // > 0 selects a fixed time step in t0 instead of disp_max
  double initial_dt = 1e-4;  // t0; reported as dt before the first step
};

// How the force balance is solved. Engine tuning, not physics: every choice here gives the
// velocities to the stated relative residual, so results agree to that precision.
struct SolverParams {
  // Reuse the last Cholesky factor as the preconditioner of conjugate gradients on the new
  // matrix (a lagged factorisation); false factorises afresh before every solve.
  bool lagged_factor = true;
  double cg_tolerance = 1e-10;  // relative residual |b - A x| / |b| of every reused-factor solve
  int refactor_iterations = 12; // a solve needing more CG iterations refactors before the next
  int max_cg_iterations = 30;   // past this the solve refactors at once and solves directly
  // Reduced gap beyond model.lub_max_gap whose pairs stay in the matrix pattern (as explicit
  // zeros until they resist), so the symbolic analysis is redone only when a pair outside it
  // starts to resist. 0 keeps exactly the resisting pairs.
  double pattern_skin = 0.2;
};

struct OutputParams {
  double every_strain = 0.01;  // strain between time-series rows
};

struct RunConfig {
  ModelParams model;
  ControlParams control;
  IntegratorParams integrator;
  SolverParams solver;
  OutputParams output;
  double target_strain = 30.0;  // total strain of the run
  std::uint64_t seed = 1;       // seeds the engine's random generator (exported with the state)
};

// Parameters of the bidisperse generator (spec §9).
struct GenerateParams {
  int particles = 500;
  double phi = 0.57;            // total volume fraction, in (0, 0.74)
  double size_ratio = 3.0;      // delta = a_l/a_s >= 1
  double large_fraction = 0.5;  // zeta = phi_l/phi, in [0, 1]
  std::uint64_t seed = 1;
};

// Returns an empty string when the run configuration is valid, otherwise a message that
// starts with the offending field's spec path, e.g. "model.kn must be >= 0".
std::string validate(const RunConfig& cfg);
std::string validate(const GenerateParams& p);

// Default stiffness rule (README): kn = max(2000, 500 S) where S is the imposed
// sigma/sigma0, or 100*gamma_dot/gamma0_dot under rate control; kt = kn/2.
double default_kn(const ControlParams& control);

}  // namespace lfdem
