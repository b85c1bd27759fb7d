// lfdem: run one LF-DEM simulation in the foreground, or generate a configuration.
#include <cstdio>
#include <string>
#include <vector>

#include "commands.hpp"
#include "lfdem/build_info.hpp"
#include "lfdem/process_memory.hpp"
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
    "  lfdem fit-jamming FILE.csv [--stress-min S --stress-max S | --rate-min R --rate-max R]\n"
    "                   [--weights se|none] [--exponent fit|X] [--prefactor fit|X] [--seed N]\n"
    "      Fit phi_J in eta_r = (1 - phi/phi_J)^-2, weighted by the points' errors, to a sweep\n"
    "      table (lfdemctl sweep table --csv; the window selects the measured stress or rate)\n"
    "      or to a CSV with columns phi, eta_r[, eta_r_se]. Prints phi_J +- its curvature and\n"
    "      bootstrap errors, chi2/dof and each point's residual.\n"
    "  lfdem fit-wyart-cates FILE.csv [--weights se|none]\n"
    "      Fit the Wyart-Cates phi_J0, phi_Jmu, sigma*, beta to every point of a sweep table\n"
    "      or of a CSV with columns phi, sigma, eta_r[, eta_r_se].\n"
    "  lfdem export SNAPSHOTS.h5 --format extxyz|lammps-dump -o OUT [--frames FIRST:LAST]\n"
    "      Write a job's snapshot frames as extended XYZ or a LAMMPS text dump (triclinic box)\n"
    "      for particle viewers (OVITO, ASE).\n"
    "  lfdem fit-relaxation FILE.csv --column eta_r [--strain-min A] [--strain-max B] [--json]\n"
    "      Fit y = A exp(-B strain) + C to a column of timeseries.csv, with standard errors.\n"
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
  if (argc > 1 && std::string(argv[1]) == "worker") lfdem::cli::block_stop_signals();
  lfdem::limit_openmp_threads(argv);
  lfdem::set_process_memory_policy();  // freed factor-sized blocks leave, large ones on huge pages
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
  if (cmd == "export") return lfdem::cli::export_command(args);
  if (cmd == "fit-relaxation") return lfdem::cli::fit_relaxation_command(args);
  if (cmd == "fit-wyart-cates") return lfdem::cli::fit_wyart_cates_command(args);
  std::fprintf(stderr, "error: unknown command '%s'\n%s", cmd.c_str(), kUsage);
  return lfdem::cli::kExitUsage;
}
