// lfdem fit-relaxation FILE.csv --column eta_r [--strain-min A] [--strain-max B] [--json]: the
// strain relaxation of the seed paper's Fig. 8, y = A exp(-B strain) + C
// (lfdem/analysis/relaxation_fit.hpp), fitted to one column of a CSV file against its strain
// column, lfdem's timeseries.csv or results exported from lfdemd. The --json reply has the keys
// of POST /v1/analysis/relaxation-fit: {"A", "B", "C", "std_errors": {"A", "B", "C"}, "rss",
// "points"} (points: how many rows the window held).
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "args.hpp"
#include "commands.hpp"
#include "fit_input.hpp"
#include "lfdem/analysis/relaxation_fit.hpp"

namespace lfdem::cli {
namespace {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

int input_error(const std::string& message) {
  std::fprintf(stderr, "error: %s\n", message.c_str());
  return kExitUsage;
}

}  // namespace

int fit_relaxation_command(const std::vector<std::string>& args) {
  std::string path, column;
  double strain_min = -HUGE_VAL, strain_max = HUGE_VAL;
  bool as_json = false;
  CLI::App app("Fit y = A exp(-B strain) + C (nonlinear least squares, with standard errors) to\n"
               "one column of a CSV file with a header line and a strain column (lfdem's\n"
               "timeseries.csv). Exit status: 0 success, 2 bad usage or bad input.",
               "lfdem fit-relaxation");
  app.add_option("FILE.csv", path, "the series: a CSV file with a strain column")->required();
  app.add_option("--column", column, "the column fitted, e.g. eta_r")->required();
  app.add_option("--strain-min", strain_min, "the window's first strain (included; default: all)")
      ->check(finite_number());
  app.add_option("--strain-max", strain_max, "the window's last strain (included; default: all)")
      ->check(finite_number());
  app.add_flag("--json", as_json,
               "print {\"A\", \"B\", \"C\", \"std_errors\": {\"A\", \"B\", \"C\"}, \"rss\", \"points\"}");
  if (const std::optional<int> rc = parse_command_line(app, args)) return *rc;
  if (strain_min > strain_max)
    return input_error("--strain-min: " + number(strain_min) + " is above --strain-max " + number(strain_max));

  std::string error;
  const std::optional<CsvFile> table = read_csv(path, error);
  if (!table) return input_error(error);
  const std::optional<std::size_t> strain_col = column_index(*table, "strain");
  if (!strain_col)
    return input_error(path + ": no column strain (the columns: " + column_list(*table) + ")");
  const std::optional<std::size_t> value_col = column_index(*table, column);
  if (!value_col)
    return input_error("--column: " + path + " has no column '" + column + "' (the columns: " +
                       column_list(*table) + ")");

  // Only the rows in the strain window must hold a number in the column fitted.
  std::vector<double> strain, value;
  std::vector<int> line_of;
  for (std::size_t r = 0; r < table->rows.size(); ++r) {
    const std::optional<double> s = cell_number(*table, r, *strain_col, error);
    if (!s) return input_error(error);
    if (*s < strain_min || *s > strain_max) continue;
    const std::optional<double> v = cell_number(*table, r, *value_col, error);
    if (!v) return input_error(error);
    strain.push_back(*s);
    value.push_back(*v);
    line_of.push_back(table->lines[r]);
  }
  const analysis::RelaxationFitOutcome o = analysis::fit_relaxation(strain, value);
  if (!o.ok) {
    std::string window;
    if (std::isfinite(strain_min) || std::isfinite(strain_max))
      window = " in the window --strain-min " + (std::isfinite(strain_min) ? number(strain_min) : "-") +
               " --strain-max " + (std::isfinite(strain_max) ? number(strain_max) : "-");
    if (o.problem.point == analysis::FitProblem::npos)
      return input_error(path + ": " + std::to_string(strain.size()) + " rows" + window + ": " + o.problem.reason);
    return input_error(path + ":" + std::to_string(line_of[o.problem.point]) + ": column " +
                       (o.problem.component == 0 ? std::string("strain") : column) + ": " + o.problem.reason);
  }
  const analysis::RelaxationFit& f = o.fit;
  if (as_json) {
    // NaN (an error the fit could not give) becomes null.
    const nlohmann::json reply = {{"A", f.A},
                                  {"B", f.B},
                                  {"C", f.C},
                                  {"std_errors", {{"A", f.se_A}, {"B", f.se_B}, {"C", f.se_C}}},
                                  {"rss", f.rss},
                                  {"points", f.points}};
    std::printf("%s\n", reply.dump().c_str());
  } else {
    std::printf("%s = A exp(-B strain) + C  (%zu points, strain %.6g..%.6g, RSS %.6g)\n", column.c_str(),
                f.points, strain.front(), strain.back(), f.rss);
    std::printf("  A = %.6g +- %.3g\n  B = %.6g +- %.3g\n  C = %.6g +- %.3g\n", f.A, f.se_A, f.B, f.se_B, f.C,
                f.se_C);
  }
  if (!f.bounded)
    std::fprintf(stderr, "warning: B sits at an end of the scanned range: no relaxation is resolved "
                         "in this window\n");
  return kExitOk;
}

}  // namespace lfdem::cli
