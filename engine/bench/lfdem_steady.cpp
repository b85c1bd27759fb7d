// Validation command: steady-state means and standard errors of time-series columns, by the
// project's estimator (lfdem_analysis steady_estimate: automatic blocking, drift flag), for one
// or more `lfdem run` outputs side by side.
// Usage: lfdem_steady [--discard S] [--columns a,b,c] TIMESERIES.csv...
// Prints one row per (file, column): samples in the window, mean, standard error, block size,
// plateau and drift flags. Reads CSV files with a header line of column names (the run's
// timeseries.csv); the strain column selects the window strain >= discard.
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "command_line.hpp"
#include "lfdem/analysis/steady_state.hpp"

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string f; std::getline(ss, f, ',');) out.push_back(f);
  return out;
}

// The named columns of a CSV file; false and a message on stderr if a column is missing or a
// value is not a number.
bool read_columns(const std::string& path, const std::vector<std::string>& names,
                  std::vector<std::vector<double>>& cols) {
  std::ifstream in(path);
  std::string line;
  if (!in || !std::getline(in, line)) {
    std::fprintf(stderr, "error: %s: cannot read a header line\n", path.c_str());
    return false;
  }
  const std::vector<std::string> header = split(line);
  std::vector<size_t> index;
  for (const std::string& n : names) {
    size_t k = 0;
    while (k < header.size() && header[k] != n) ++k;
    if (k == header.size()) {
      std::fprintf(stderr, "error: %s: no column '%s'\n", path.c_str(), n.c_str());
      return false;
    }
    index.push_back(k);
  }
  cols.assign(names.size(), {});
  for (int row = 2; std::getline(in, line); ++row) {
    const std::vector<std::string> f = split(line);
    for (size_t c = 0; c < index.size(); ++c) {
      char* end = nullptr;
      const double v = index[c] < f.size() ? std::strtod(f[index[c]].c_str(), &end) : NAN;
      if (!end || *end != '\0' || f[index[c]].empty()) {
        std::fprintf(stderr, "error: %s line %d: column '%s' is not a number\n", path.c_str(), row,
                     names[c].c_str());
        return false;
      }
      cols[c].push_back(v);
    }
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Steady-state mean and standard error of time-series columns.", "lfdem_steady"};
  double discard = 1;
  std::vector<std::string> columns = {"eta_r", "N2", "contacts_per_particle"};
  std::vector<std::string> files;
  app.add_option("--discard", discard, "strain discarded before the averages")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app.add_option("--columns", columns, "columns to estimate, comma-separated")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("files", files, "timeseries.csv files")->required()->check(CLI::ExistingFile);
  if (const std::optional<int> rc = parse_bench_args(app, argc, argv)) return *rc;
  std::vector<std::string> names = {"strain"};
  names.insert(names.end(), columns.begin(), columns.end());
  std::printf("%-40s %-24s %7s %14s %12s %6s %8s %6s\n", "file", "column", "samples", "mean",
              "std_error", "block", "plateau", "drift");
  for (const std::string& path : files) {
    std::vector<std::vector<double>> cols;
    if (!read_columns(path, names, cols)) return 1;
    for (size_t c = 1; c < names.size(); ++c) {
      const lfdem::analysis::SteadyEstimate e =
          lfdem::analysis::steady_estimate(cols[0], cols[c], discard);
      std::printf("%-40s %-24s %7zu %14.6g %12.4g %6zu %8s %6s\n", path.c_str(), names[c].c_str(),
                  e.samples, e.mean, e.std_error, e.block_size, e.plateau ? "yes" : "no",
                  e.drift ? "yes" : "no");
    }
  }
  return 0;
}
