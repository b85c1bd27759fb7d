// lfdem fit-jamming FILE.csv: the jamming-fraction fit (lfdem/analysis/jamming_fit.hpp) of the
// (phi, eta_r) points of a CSV file. The file has a header line naming its columns, among them
// `phi` and `eta_r` (any others, e.g. a sweep table's, are ignored); blank lines and lines
// starting with '#' are skipped. Every error names the line and the column.
#include <cstdio>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "args.hpp"
#include "commands.hpp"
#include "lfdem/analysis/jamming_fit.hpp"

namespace lfdem::cli {
namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      cells.push_back(trim(cur));
      cur.clear();
    } else {
      cur.push_back(c);
    }
  }
  cells.push_back(trim(cur));
  return cells;
}

int input_error(const std::string& message) {
  std::fprintf(stderr, "error: %s\n", message.c_str());
  return kExitUsage;
}

}  // namespace

int fit_jamming_command(const std::vector<std::string>& args) {
  std::string path;
  CLI::App app("Fit phi_J in eta_r = (1 - phi/phi_J)^-2 (least squares on eta_r) to the phi and\n"
               "eta_r columns of a CSV file with a header line (other columns are ignored).\n"
               "Exit status: 0 success, 2 bad usage or bad input (the error names the line).",
               "lfdem fit-jamming");
  app.add_option("FILE.csv", path, "the points: a CSV file with columns phi and eta_r")
      ->required();
  if (const std::optional<int> rc = parse_command_line(app, args)) return *rc;
  std::ifstream in(path);
  if (!in) return input_error("cannot read " + path);

  std::vector<analysis::JammingPoint> points;
  std::vector<int> line_of;  // the file line of each point
  std::size_t phi_col = 0, eta_col = 0, columns = 0;
  bool have_header = false;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const std::vector<std::string> cells = split_cells(t);
    const std::string where = path + ":" + std::to_string(number);
    if (!have_header) {
      bool phi = false, eta = false;
      for (std::size_t i = 0; i < cells.size(); ++i) {
        if (cells[i] == "phi" && !phi) phi_col = i, phi = true;
        else if (cells[i] == "eta_r" && !eta) eta_col = i, eta = true;
      }
      if (!phi || !eta)
        return input_error(where + ": the header has no column " + (phi ? "eta_r" : "phi") +
                           " (it needs phi and eta_r)");
      columns = cells.size();
      have_header = true;
      continue;
    }
    if (cells.size() != columns)
      return input_error(where + ": " + std::to_string(cells.size()) + " cells, the header has " +
                         std::to_string(columns));
    double v[2];
    const std::size_t cols[2] = {phi_col, eta_col};
    const char* names[2] = {"phi", "eta_r"};
    for (int k = 0; k < 2; ++k) {
      const auto x = to_double(cells[cols[k]]);
      if (!x)
        return input_error(where + ": column " + names[k] + ": '" + cells[cols[k]] +
                           "' is not a number");
      v[k] = *x;
    }
    points.push_back({v[0], v[1]});
    line_of.push_back(number);
  }
  if (!have_header) return input_error(path + ": no header line (it needs columns phi,eta_r)");

  const analysis::JammingFitOutcome o = analysis::fit_jamming(points);
  if (!o.ok) {
    if (o.problem.point == analysis::FitProblem::npos)
      return input_error(path + ": " + o.problem.reason);
    return input_error(path + ":" + std::to_string(line_of[o.problem.point]) + ": column " +
                       (o.problem.component == 0 ? "phi" : "eta_r") + ": " + o.problem.reason);
  }
  const analysis::JammingFit& f = o.fit;
  std::printf("phi_J = %.5f +- %.5f  (%zu points; eta_r = (1 - phi/phi_J)^-2, least squares on "
              "eta_r, RSS %.6g)\n",
              f.phi_j, f.std_error, points.size(), f.rss);
  std::printf("%10s %12s %12s %12s\n", "phi", "eta_r", "law", "residual");
  for (std::size_t i = 0; i < points.size(); ++i)
    std::printf("%10.5g %12.6g %12.6g %12.4g\n", points[i].phi, points[i].eta_r,
                analysis::jamming_law(points[i].phi, f.phi_j), f.residuals[i]);
  return kExitOk;
}

}  // namespace lfdem::cli
