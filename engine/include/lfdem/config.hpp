// Typed configuration of one LF-DEM run. Plain data, defaults at the declarations.
//
// Units are the repulsion units of the model spec (§1): lengths in a_s (small radius),
// forces in F_R*, stiffnesses in F_R*/a_s, stress in sigma0 = F_R*/(6 pi a_s^2),
// rate in gamma0_dot, time in t0 = 1/gamma0_dot. Internally 6 pi eta0 = 1.
#pragma once

#include <cstdint>
#include <string>

#include "lfdem/error.hpp"

namespace lfdem {

// The enums of the run spec with their spec names, written once: X(enumerator, "name"). The
// enum, its name list (enum_names) and so the parser, the canonical form, the messages and the
// documents all expand these; the enumerators' order is the names' order.
#define LFDEM_LUBRICATION_MODELS(X) X(None, "none") X(Normal, "normal") X(Tangential, "tangential")
#define LFDEM_INTEGRATION_SCHEMES(X) X(PredictorCorrector, "predictor_corrector") X(Euler, "euler")
// The spec keys control.stress and control.rate.
#define LFDEM_CONTROL_MODES(X) X(Stress, "stress") X(Rate, "rate")
// Coefficient used for the Omega' term of the GU stresslet (spec §8 DISAGREE):
// Y^M gives parity with the reference code, Y^H follows Jeffrey.
#define LFDEM_ROTLET_COEFFICIENTS(X) X(YM, "YM") X(YH, "YH")

#define LFDEM_ENUMERATOR_(e, name) e,
#define LFDEM_ENUM_NAME_(e, name) name,
enum class LubricationModel { LFDEM_LUBRICATION_MODELS(LFDEM_ENUMERATOR_) };
enum class IntegrationScheme { LFDEM_INTEGRATION_SCHEMES(LFDEM_ENUMERATOR_) };
enum class ControlMode { LFDEM_CONTROL_MODES(LFDEM_ENUMERATOR_) };
enum class RotletStressCoefficient { LFDEM_ROTLET_COEFFICIENTS(LFDEM_ENUMERATOR_) };

// The spec names of an enum, in enumerator order: names[static_cast<int>(e)] names e.
struct NameList {
  const char* const* names = nullptr;
  int count = 0;
  // "none, normal, tangential"
  std::string joined(const char* quote = "") const;
};
template <class E>
NameList enum_names();
#define LFDEM_ENUM_NAMES_(E, LIST)                                        \
  template <>                                                             \
  inline NameList enum_names<E>() {                                       \
    static constexpr const char* kNames[] = {LIST(LFDEM_ENUM_NAME_)};     \
    return {kNames, static_cast<int>(sizeof kNames / sizeof kNames[0])};  \
  }
LFDEM_ENUM_NAMES_(LubricationModel, LFDEM_LUBRICATION_MODELS)
LFDEM_ENUM_NAMES_(IntegrationScheme, LFDEM_INTEGRATION_SCHEMES)
LFDEM_ENUM_NAMES_(ControlMode, LFDEM_CONTROL_MODES)
LFDEM_ENUM_NAMES_(RotletStressCoefficient, LFDEM_ROTLET_COEFFICIENTS)
#undef LFDEM_ENUM_NAMES_
// The spec name of e ("?" for a value outside the enum).
template <class E>
const char* enum_name(E e) {
  const NameList l = enum_names<E>();
  const int i = static_cast<int>(e);
  return i >= 0 && i < l.count ? l.names[i] : "?";
}

// The default stiffness rule's constants (default_kn, default_kt below). Overlaps grow as
// sigma/kn: the validation runs (validation/) measured a largest overlap of about 9 sigma/kn of
// the pair's mean radius, so 500 sigma keeps it near 2 %. Under rate control eta_r ~ 100 turns
// the rate into a stress.
constexpr double kKnFloor = 2000;
constexpr double kKnPerStress = 500;
constexpr double kStressPerRate = 100;
constexpr double kKtOverKn = 0.5;

struct ModelParams {
  double friction = 1.0;            // Coulomb coefficient mu (static = dynamic), >= 0
  double debye_length = 0.05;       // repulsion decay length lambda_D in a_s; 0 switches repulsion off
  double repulsion_amplitude = 1.0; // F_R* in repulsion units (1 by definition); 0 switches it off
  LubricationModel lubrication = LubricationModel::Tangential;
  double lub_regularization = 1e-3;  // epsilon: L = 1/(xi + epsilon)
  double lub_max_gap = 0.5;          // reduced cut-off gap g of the pair range
  double kn = kKnFloor;              // normal stiffness, F_R*/a_s (the spec: default_kn)
  double kt = kKtOverKn * kKnFloor;  // tangential stiffness, F_R*/a_s (the spec: default_kt)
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
  // Cost rule for refactoring (0 turns it off): a factorisation is worth about
  // flops(factorisation) / (factor_speed_ratio * flops(one CG iteration)) iterations, since the
  // dense kernels of the factorisation run that many times faster per flop than the memory-bound
  // triangular solves. The next factor() refactors once the latest solves need at least as many
  // iterations as the mean cost per solve since the last factorisation, itself included (the
  // interval that minimises the mean when iterations grow as the factor ages). 3 fits the
  // single-precision factorisation (float_factorisation, 2.3-3x faster than CHOLMOD's in double,
  // whose ratio was 1.4) on the 2-core AMD EPYC test machines (engine/README.md).
  double factor_speed_ratio = 3;
  int max_cg_iterations = 30;   // past this the solve refactors at once and solves directly
  // Reduced gap beyond model.lub_max_gap whose pairs stay in the matrix pattern (as explicit
  // zeros until they resist), so the pattern changes only when a pair outside it starts to
  // resist (and the solver then analyses it, see lag_pattern_changes). 0 keeps exactly the
  // resisting pairs.
  double pattern_skin = 0.05;
  // With lagged_factor: a changed pattern keeps the lagged factor, which preconditions the new
  // matrix as well as it did the old one (CG's products read the matrix, not the factor's
  // pattern); the analysis of the new pattern waits for the next refactorisation. false
  // analyses and factorises at every pattern change.
  bool lag_pattern_changes = true;
  // Start CG from X_{k-1} + X_{k-2} - X_{k-3} (the last solutions of the same width) instead of
  // X_{k-1}.
  bool extrapolate_guess = true;
  // Precondition CG with the lagged factor rescaled by the particles' diagonal blocks, T^T (L
  // L^T)^-1 T with T_i = C0_i C_i^-1 from the Cholesky factors of particle i's diagonal block in
  // the factorised and in the current matrix (src/block_rescaling.hpp), instead of (L L^T)^-1:
  // the preconditioner then follows the blocks of particles that close in or draw apart since
  // the factorisation.
  bool rescale_blocks = true;
  // Precondition CG with a single-precision copy of the factor, two columns per pass over it
  // (CHOLMOD's double factor, one column at a time, otherwise). The acceptance bound is the same
  // (cg_tolerance on the true residual in double); direct solves keep the double factor.
  bool float_preconditioner = true;
  // With lagged_factor and float_preconditioner: factorise in single precision (our own
  // supernodal factorisation on CHOLMOD's analysis) instead of CHOLMOD's double factorisation
  // and its copy; every solve is then CG, the first after a factorisation too. A pivot that
  // fails in single precision falls back to CHOLMOD in double for that factorisation.
  bool float_factorisation = true;
  // With float_preconditioner: the preconditioner's passes read the factor in half precision
  // (IEEE binary16, a power-of-two scale per column of L; FloatFactor::compress), half the
  // bytes of a single-precision pass: at every size where the CPU has AVX-512, else from
  // 16 MiB of single-precision values (N ~ 1500) on (FloatFactor::half_min_bytes). Where the
  // CPU lacks AVX2, FMA or F16C the single-precision factor is read.
  bool half_preconditioner = true;
};

struct OutputParams {
  double every_strain = 0.01;  // strain between time-series rows
};

// How a run is executed, not what it computes: not a spec key (set by `lfdem run --threads`
// and `lfdemd --threads-per-job`), and results do not depend on it (engine/README.md, Threads).
struct ExecutionParams {
  int threads = 1;  // threads of the run's parallel parts (preconditioner solves, CG products)
};
inline constexpr int kMaxEngineThreads = 64;  // the largest ExecutionParams::threads accepted

struct RunConfig {
  ModelParams model;
  ControlParams control;
  IntegratorParams integrator;
  SolverParams solver;
  OutputParams output;
  ExecutionParams execution;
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

// The ranges a run can meet, written once (each rule below and the spec parser use these).
// Limits of one run: its strain, and the rows and checkpoints it may write.
constexpr double kMaxStrain = 1e5;               // strain and until.max_strain
constexpr double kMaxRowsPerRun = 1e6;           // strain / output.every_strain
constexpr double kMinOutputInterval = 1e-6;      // output.every_strain, absolute floor
constexpr double kMaxCheckpointsPerRun = 1e5;    // strain / output.checkpoint_every_strain
// integrator.fixed_dt in t0: above the engine's step floor (1e-14) with room to land on
// output strains, and below a step that would cross many output points at once.
constexpr double kMinFixedDt = 1e-10;
constexpr double kMaxFixedDt = 1.0;
// control.stress (sigma/sigma0) and control.rate (gamma_dot/gamma0_dot): the range where a run
// advances. The time step is held near disp_max of non-affine motion, which the repulsion keeps
// going whatever the flow, so the strain per step falls in proportion to the control value:
// measured at rate 1e-4 (N = 60, phi 0.5), 2e-5 of strain a step, 500 steps an output interval
// of 0.01. At 1e-8 the same interval takes some 5e6 steps, past the engine's budget of 1e6: the
// run spins at strain 0 for hours, then fails. Above kMaxControlValue the default stiffness
// (kn = 500 S) and the forces it gives come within a few decades of overflow.
constexpr double kMinControlValue = 1e-4;
constexpr double kMaxControlValue = 1e8;
// Generated particle counts: at least 2, at most what the memory of this machine holds
// (particle_bytes below), and never above 10^6. kBytesPerParticle is the measured peak
// resident memory per particle at kMemoryMeasuredAt particles of a run whose factorisation
// falls back to CHOLMOD in double (a pivot lost in single precision, solver.float_factorisation):
// `lfdem_bench --float-factorisation 0` 57.1 KiB with CHOLMOD's factor, plus the 1.5 KiB by
// which `lfdem run` exceeds lfdem_bench, rounded up (validation/memory_skin.txt); phi 0.57,
// delta 3, one run over 0.015 strain at sigma/sigma0 = 1, /usr/bin/time. A run that never falls
// back peaks at 39.9 KiB, but the fallback can come at any step, so the budget keeps the larger
// figure (66 KiB with the wider pattern skin before be7bbc8). Most of it is the Cholesky factor
// (engine/README.md, "Memory"), whose size
// per particle grows about as N^kFactorGrowth (nested dissection in 3-d: 47 MB at N = 2000,
// 320 MB at 8000), so beyond that size the budget per particle grows with it.
constexpr long long kMaxParticlesCeiling = 1000000;
constexpr long long kMemoryMeasuredAt = 8000;
constexpr long long kBytesPerParticle = 60 * 1024;
constexpr double kFactorGrowth = 0.38;
// The budget of a run of n particles: n kBytesPerParticle (n / kMemoryMeasuredAt)^kFactorGrowth
// above kMemoryMeasuredAt, n kBytesPerParticle below.
double particle_bytes(long long n);
long long max_particles();  // min(kMaxParticlesCeiling, the largest n whose budget fits memory)
// The particles rule on the count as given (not yet narrowed to int).
Status check_particle_count(const std::string& field, long long n);

// Validation, the one value from the engine's rules through the run spec to the daemon's HTTP
// edge (where spec_bridge turns it into a Problem with "field" and "detail"): ok, or the first
// rule that fails as an invalid-argument Error naming its field, the dotted spec path of
// lfdem/spec_keys.def: {kInvalidArgument, "model.kn", "must be >= 0 (got -1)"}.
Status check(const RunConfig& cfg);
Status check(const GenerateParams& p);

// The defaults of model.kn and model.kt when the spec leaves them out, and their rule as text
// for the documents (the README, the OpenAPI schema, lfdem run --help), built from the same
// constants (config.cpp) so that the rule is written once.
double default_kn(const ControlParams& control);
double default_kt(double kn);
std::string default_kn_rule();
std::string default_kt_rule();

}  // namespace lfdem
