// lfdem generate: a bidisperse configuration (spec §9) written in the reference text format.
#include <cstdio>
#include <fstream>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>

#include "args.hpp"
#include "commands.hpp"
#include "lfdem/config.hpp"
#include "lfdem/configuration.hpp"

namespace lfdem::cli {
namespace {

// check() names spec fields; on this command line the user typed flags.
const std::map<std::string, std::string> kFlagOfField = {
    {"configuration.generate.particles", "--particles"},
    {"configuration.generate.phi", "--phi"},
    {"configuration.generate.size_ratio", "--size-ratio"},
    {"configuration.generate.large_fraction", "--large-fraction"},
    {"configuration.generate.seed", "--seed"},
};

int usage_error(const std::string& message) {
  std::fprintf(stderr, "error: %s\n(see lfdem --help)\n", message.c_str());
  return kExitUsage;
}

}  // namespace

int generate_command(const std::vector<std::string>& args) {
  GenerateParams p;  // its member defaults are the flags' defaults
  std::string out;
  CLI::App app("Write a random bidisperse configuration without overlaps, in the reference code's\n"
               "text format. Exit status: 0 success, 1 the write failed, 2 bad usage.",
               "lfdem generate");
  // Ranges that check() checks are left to it, so one message names the flag and the rule.
  app.add_option("--particles", p.particles, "number of particles N")
      ->required()
      ->check(CLI::Range(2, 1000000000));
  app.add_option("--phi", p.phi, "volume fraction")->required()->check(finite_number());
  app.add_option("--size-ratio", p.size_ratio, "large to small radius ratio")
      ->capture_default_str()
      ->check(finite_number());
  app.add_option("--large-fraction", p.large_fraction, "volume fraction of large particles")
      ->capture_default_str()
      ->check(finite_number());
  app.add_option("--seed", p.seed, "random seed (non-negative integer)")
      ->capture_default_str()
      ->check(non_negative_integer());
  app.add_option("-o,--out", out, "the configuration file CONF.dat")->required();
  if (const std::optional<int> rc = parse_command_line(app, args)) return *rc;
  if (const Status st = check(p); !st.ok()) {
    const Error& e = st.error();
    const auto flag = kFlagOfField.find(e.field);
    return usage_error((flag != kFlagOfField.end() ? flag->second : e.field) + ": " + e.reason);
  }

  Result<Configuration> made = generate_bidisperse(p);
  if (!made.ok()) {
    std::fprintf(stderr, "error: %s\n", made.error().message().c_str());
    return kExitFailed;
  }
  const Configuration& c = *made;
  // Write beside the target and rename, so an interrupted run never leaves half a file.
  const std::string tmp = out + ".tmp";
  {
    std::ofstream f(tmp);
    write_text_configuration(f, c);
    f.flush();
    if (!f) {
      std::fprintf(stderr, "error: cannot write %s\n", tmp.c_str());
      std::remove(tmp.c_str());
      return kExitFailed;
    }
  }
  if (std::rename(tmp.c_str(), out.c_str()) != 0) {
    std::fprintf(stderr, "error: cannot rename %s to %s\n", tmp.c_str(), out.c_str());
    std::remove(tmp.c_str());
    return kExitFailed;
  }
  const SpeciesCounts counts = species_counts(p);
  std::fprintf(stderr, "wrote %s: %d particles (%d small, %d large), L = %.6g, phi = %.6g\n",
               out.c_str(), p.particles, counts.small, counts.large, c.box[0], p.phi);
  return kExitOk;
}

}  // namespace lfdem::cli
