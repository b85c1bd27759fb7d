// Validation of the typed run configuration and generator parameters.
//
// The rules and field names are the rows of lfdem/spec_keys.def (check_key
// gives the message); this file walks them in order and adds the rules that
// involve more than one key. Every error names the field's spec path, so the
// JSON layer and the lfdem command can report "model.kn must be >= 0 (got -1)"
// without knowing which struct member the rule came from. The limits are in
// config.hpp.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <type_traits>

#include "lfdem/config.hpp"
#include "lfdem/configuration.hpp"
#include "lfdem/spec_keys.hpp"

namespace lfdem {
namespace {

// A member as the number its rule reads (an enum as its index).
template <class T> double as_number(const T &v) {
  if constexpr (std::is_enum_v<T>) {
    return static_cast<double>(static_cast<int>(v));
  } else {
    return static_cast<double>(v);
  }
}

// Getters parallel to key_table(): the Run and Engine rows read a RunConfig,
// the Generate rows a GenerateParams; the others (the spec library's) are null
// here.
using RunGetter = double (*)(const RunConfig &);
using GenerateGetter = double (*)(const GenerateParams &);
#define LFDEM_RUN_GET_Run(member)                                              \
  +[](const RunConfig &c) { return as_number(c.member); }
#define LFDEM_RUN_GET_Engine(member) LFDEM_RUN_GET_Run(member)
#define LFDEM_RUN_GET_Generate(member) nullptr
#define LFDEM_RUN_GET_Spec(member) nullptr
#define LFDEM_RUN_GET_Until(member) nullptr
#define LFDEM_RUN_GET_Source(member) nullptr
#define LFDEM_GEN_GET_Generate(member)                                         \
  +[](const GenerateParams &g) { return as_number(g.member); }
#define LFDEM_GEN_GET_Run(member) nullptr
#define LFDEM_GEN_GET_Engine(member) nullptr
#define LFDEM_GEN_GET_Spec(member) nullptr
#define LFDEM_GEN_GET_Until(member) nullptr
#define LFDEM_GEN_GET_Source(member) nullptr
const RunGetter kRunGetters[] = {
#define LFDEM_SPEC_KEY(owner, path, member, ...) LFDEM_RUN_GET_##owner(member),
#include "lfdem/spec_keys.def"
#undef LFDEM_SPEC_KEY
};
const GenerateGetter kGenerateGetters[] = {
#define LFDEM_SPEC_KEY(owner, path, member, ...) LFDEM_GEN_GET_##owner(member),
#include "lfdem/spec_keys.def"
#undef LFDEM_SPEC_KEY
};

bool in_section(const char *path, const std::string &section) {
  const std::string p = path;
  return p == section || p.rfind(section + ".", 0) == 0;
}

// The rows of one section of a RunConfig, in table order. Of control's rows
// only the imposed one applies; integrator.fixed_dt = 0 is RunConfig's adaptive
// step.
Status check_section(const RunConfig &cfg, const std::string &section) {
  const std::vector<KeyInfo> &rows = key_table();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (kRunGetters[i] == nullptr || !in_section(rows[i].path, section))
      continue;
    if (section == "control" &&
        rows[i].path != "control." + std::string(enum_name(cfg.control.mode)))
      continue;
    if (rows[i].path == std::string("integrator.fixed_dt") &&
        cfg.integrator.fixed_dt == 0)
      continue;
    if (Status st = check_key(rows[i], kRunGetters[i](cfg)); !st.ok())
      return st;
  }
  return {};
}

} // namespace

double particle_bytes(long long n) {
  const double per = static_cast<double>(kBytesPerParticle);
  const double x = static_cast<double>(n) / kMemoryMeasuredAt;
  return static_cast<double>(n) * per * (x > 1 ? std::pow(x, kFactorGrowth) : 1.0);
}

long long max_particles() {
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long page_size = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page_size <= 0)
    return kMaxParticlesCeiling;
  const double bytes = static_cast<double>(pages) * page_size;
  // particle_bytes inverted: linear up to kMemoryMeasuredAt, then n^(1 + kFactorGrowth).
  double fits = bytes / kBytesPerParticle;
  if (fits > kMemoryMeasuredAt)
    fits = kMemoryMeasuredAt * std::pow(fits / kMemoryMeasuredAt, 1 / (1 + kFactorGrowth));
  long long n = fits < kMaxParticlesCeiling ? static_cast<long long>(fits) : kMaxParticlesCeiling;
  while (n > 2 && particle_bytes(n) > bytes) --n;  // rounding of pow
  return n;
}

Status check_particle_count(const std::string &field, long long n) {
  const long long most = max_particles();
  if (n >= 2 && n <= most)
    return {};
  std::string why = "must be in [2, " + std::to_string(most) + "] (got " +
                    std::to_string(n) + ")";
  if (most < kMaxParticlesCeiling)
    why += ": " + std::to_string(most) + " particles of about " +
           std::to_string(static_cast<long long>(particle_bytes(most) / most / 1024)) +
           " KiB each fill this machine's memory";
  return Error::invalid(field, why);
}

Status check(const RunConfig &cfg) {
  for (const char *section : {"model", "control", "integrator", "solver"}) {
    if (std::string(section) == "control" &&
        std::string(enum_name(cfg.control.mode)) == "?")
      return Error::invalid("control", "must be one of " +
                                           enum_names<ControlMode>().joined());
    if (Status st = check_section(cfg, section); !st.ok())
      return st;
  }
  if (cfg.execution.threads < 1 || cfg.execution.threads > kMaxEngineThreads)
    return Error::invalid("threads", "must be in [1, " + std::to_string(kMaxEngineThreads) +
                                         "] (got " + std::to_string(cfg.execution.threads) + ")");
  const SolverParams &p = cfg.solver;
  if (p.max_cg_iterations < p.refactor_iterations)
    return Error::invalid("solver.max_cg_iterations",
                          "must be >= solver.refactor_iterations (got " +
                              std::to_string(p.max_cg_iterations) + ")");
  // The length of the run and its output interval: a run must end, and write a
  // bounded number of rows whose strains the engine can tell apart.
  if (Status st = check_section(cfg, "strain"); !st.ok())
    return st;
  if (Status st = check_section(cfg, "output"); !st.ok())
    return st;
  const double every = cfg.output.every_strain;
  const double least =
      std::max(kMinOutputInterval, cfg.target_strain / kMaxRowsPerRun);
  if (!(every >= least))
    return Error::invalid(
        "output.every_strain",
        "must be >= " + format_number(least) + ": at least " +
            format_number(kMinOutputInterval) + ", and a run of strain " +
            format_number(cfg.target_strain) + " writes at most " +
            format_number(kMaxRowsPerRun) + " rows (got " +
            format_number(every) + ")");
  return {};
}

Status check(const GenerateParams &p) {
  const std::vector<KeyInfo> &rows = key_table();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (kGenerateGetters[i] == nullptr)
      continue;
    // The particles rule reads the count itself (as given, before any
    // narrowing).
    const Status st = rows[i].rule.integer
                          ? rows[i].rule.integer(rows[i].path, p.particles)
                          : check_key(rows[i], kGenerateGetters[i](p));
    if (!st.ok())
      return st;
  }
  // The minimum-image convention only finds every contact if no particle can
  // touch its own image, i.e. when the box is wider than two of the largest
  // diameters.
  const SpeciesCounts counts = species_counts(p);
  auto fits = [](const SpeciesCounts& c, double size_ratio) {
    return c.box_side > 4 * (c.large > 0 ? size_ratio : 1.0);
  };
  const double largest_radius = counts.large > 0 ? p.size_ratio : 1.0;
  if (!fits(counts, p.size_ratio)) {
    // The box grows as N^(1/3) at fixed phi and size ratio: the first N that fits is near.
    GenerateParams q = p;
    std::string smallest;
    for (q.particles = p.particles + 1; q.particles <= 100 * p.particles + 100000; ++q.particles)
      if (fits(species_counts(q), q.size_ratio)) {
        smallest = "; the smallest that fits is " + std::to_string(q.particles);
        break;
      }
    return Error::invalid(
        "configuration.generate.particles",
        "is too small for this phi and size_ratio: the box side " +
            format_number(counts.box_side) +
            " must exceed two largest diameters (" +
            format_number(4 * largest_radius) + ")" + smallest);
  }
  return {};
}

double default_kn(const ControlParams &control) {
  const double s = control.mode == ControlMode::Stress
                       ? control.value
                       : kStressPerRate * control.value;
  return std::max(kKnFloor, kKnPerStress * s);
}

double default_kt(double kn) { return kKtOverKn * kn; }

std::string default_kn_rule() {
  return "max(" + format_number(kKnFloor) + ", " + format_number(kKnPerStress) +
         " S), S = control.stress, or " + format_number(kStressPerRate) +
         " control.rate";
}

std::string default_kt_rule() { return format_number(kKtOverKn) + " kn"; }

} // namespace lfdem
