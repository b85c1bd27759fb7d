// lfdem: run one LF-DEM simulation in the foreground, or generate a configuration.
#include <cstdio>
#include <string>
#include <vector>

#include "commands.hpp"
#include "lfdem/build_info.hpp"
#include "lfdem/threads.hpp"

namespace {

const char* kUsage =
    "usage:\n"
    "  lfdem run SPEC.json --out DIR\n"
    "      Run the simulation described by the JSON run spec. Writes DIR/spec.json (the spec\n"
    "      with every default filled in) and DIR/timeseries.csv (one row per output point,\n"
    "      the first at strain 0, flushed as it goes). Progress goes to stderr.\n"
    "  lfdem generate --particles N --phi PHI [--size-ratio D] [--large-fraction Z]\n"
    "                 [--seed S] -o CONF.dat\n"
    "      Write a random bidisperse configuration without overlaps, in the reference code's\n"
    "      text format (the flags' defaults: lfdem generate --help).\n"
    "  lfdem fit-jamming FILE.csv\n"
    "      Fit phi_J in eta_r = (1 - phi/phi_J)^-2 (least squares on eta_r) to the phi and\n"
    "      eta_r columns of a CSV file with a header line (other columns are ignored).\n"
    "      Prints phi_J +- its standard error and each point's residual.\n"
    "  lfdem worker --job-dir DIR\n"
    "      Run or resume the lfdemd job in DIR (DIR/spec.json, checkpoints, results), as a\n"
    "      Slurm batch script does. SIGTERM/SIGUSR1: checkpoint and exit 3. DIR/status.json\n"
    "      is its heartbeat and outcome.\n"
    "  lfdem COMMAND --help\n"
    "      The flags of one command, with their defaults and checks.\n"
    "  lfdem --help | --version\n"
    "\n"
    "Exit status: 0 success, 1 the run failed, 2 bad usage, a rejected spec or bad input,\n"
    "3 (worker) checkpointed on a signal.\n";

}  // namespace

int main(int argc, char** argv) {
  lfdem::limit_openmp_threads(argv);
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    std::fputs(kUsage, stderr);
    return lfdem::cli::kExitUsage;
  }
  const std::string cmd = args.front();
  args.erase(args.begin());
  if (cmd == "--help" || cmd == "-h" || cmd == "help") {
    std::fputs(kUsage, stdout);
    return lfdem::cli::kExitOk;
  }
  if (cmd == "--version") {
    std::printf("%s\n", lfdem::build::version_line("lfdem").c_str());
    return lfdem::cli::kExitOk;
  }
  if (cmd == "run") return lfdem::cli::run_command(args);
  if (cmd == "generate") return lfdem::cli::generate_command(args);
  if (cmd == "worker") return lfdem::cli::worker_command(args);
  if (cmd == "fit-jamming") return lfdem::cli::fit_jamming_command(args);
  std::fprintf(stderr, "error: unknown command '%s'\n%s", cmd.c_str(), kUsage);
  return lfdem::cli::kExitUsage;
}
