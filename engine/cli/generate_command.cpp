// lfdem generate: a bidisperse configuration (spec §9) written in the reference text format.
#include <cstdio>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>

#include "args.hpp"
#include "commands.hpp"
#include "lfdem/config.hpp"
#include "lfdem/configuration.hpp"

namespace lfdem::cli {
namespace {

// validate() names spec fields; on this command line the user typed flags.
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
  const ParsedArgs a = parse_args(
      args, {"--particles", "--phi", "--size-ratio", "--large-fraction", "--seed", "-o", "--out"});
  if (!a.error.empty()) return usage_error(a.error);
  if (!a.positional.empty()) return usage_error("unexpected argument '" + a.positional[0] + "'");
  for (const char* required : {"--particles", "--phi"}) {
    if (!a.flags.count(required)) return usage_error(std::string(required) + " is required");
  }
  std::string out;
  if (a.flags.count("-o")) out = a.flags.at("-o");
  if (a.flags.count("--out")) {
    if (!out.empty()) return usage_error("give -o or --out, not both");
    out = a.flags.at("--out");
  }
  if (out.empty()) return usage_error("-o CONF.dat is required");

  GenerateParams p;
  const auto n = to_integer(a.flags.at("--particles"));
  if (!n || *n < 2 || *n > 1000000000) return usage_error("--particles must be an integer >= 2");
  p.particles = static_cast<int>(*n);
  struct Real {
    const char* flag;
    double* target;
  };
  for (const Real& r : {Real{"--phi", &p.phi}, Real{"--size-ratio", &p.size_ratio},
                        Real{"--large-fraction", &p.large_fraction}}) {
    if (!a.flags.count(r.flag)) continue;
    const auto v = to_double(a.flags.at(r.flag));
    if (!v) return usage_error(std::string(r.flag) + " must be a number");
    *r.target = *v;
  }
  if (a.flags.count("--seed")) {
    const auto s = to_integer(a.flags.at("--seed"));
    if (!s || *s < 0) return usage_error("--seed must be a non-negative integer");
    p.seed = static_cast<std::uint64_t>(*s);
  }
  if (const auto e = check(p)) {
    const auto flag = kFlagOfField.find(e->field);
    return usage_error((flag != kFlagOfField.end() ? flag->second : e->field) + ": " + e->reason);
  }

  Configuration c;
  try {
    c = generate_bidisperse(p);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitFailed;
  }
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
