// The benchmarks' command lines: each main declares its flags on a CLI::App (one definition per
// flag: name, type, check, default, help) and calls parse_bench_args; and the system they run.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <cstdio>
#include <optional>

#include "lfdem/configuration.hpp"

// The benchmarks' system: the paper's bidisperse suspension at phi = 0.57, size ratio 3, large
// volume fraction 0.5, with N particles from generator seed `seed`.
inline lfdem::GenerateParams paper_system(int particles, std::uint64_t seed = 1) {
  lfdem::GenerateParams g;
  g.particles = particles;
  g.phi = 0.57;
  g.size_ratio = 3;
  g.large_fraction = 0.5;
  g.seed = seed;
  return g;
}

// Nothing when the benchmark should run; otherwise its exit status: 0 after --help (printed to
// stdout), 2 after a bad command line (the error, naming the flag, on stderr).
inline std::optional<int> parse_bench_args(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(app.help().c_str(), stdout);
    return 0;
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "error: %s\n(see %s --help)\n", e.what(), app.get_name().c_str());
    return 2;
  }
  return std::nullopt;
}
