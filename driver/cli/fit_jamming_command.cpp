// lfdem fit-jamming FILE.csv: the jamming-fraction fit (lfdem/analysis/jamming_fit.hpp) of a
// CSV file (fit_input.hpp): a sweep table as `lfdemctl sweep table --csv` writes it, whose
// fitted rows (aggregated over replicas) in the window of measured stress or rate
// (--stress-min/--stress-max or --rate-min/--rate-max; all rows without one) are grouped per
// phi as the daemon's sweep form does; or a plain file with columns phi, eta_r and optionally
// eta_r_se. Every error names the line and the column (or the phi of a sweep table's group).
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "args.hpp"
#include "commands.hpp"
#include "fit_input.hpp"
#include "lfdem/analysis/flow_table.hpp"
#include "lfdem/analysis/jamming_fit.hpp"

namespace lfdem::cli {
namespace {

int input_error(const std::string& message) {
  std::fprintf(stderr, "error: %s\n", message.c_str());
  return kExitUsage;
}

// "fit" frees the parameter, a number > 0 fixes it; nullopt for anything else.
std::optional<double> fixed_or_free(const std::string& v, bool& free) {
  free = v == "fit";
  if (free) return 0.0;
  const auto x = to_double(v);
  if (!x || !(*x > 0)) return std::nullopt;
  return *x;
}

}  // namespace

int fit_jamming_command(const std::vector<std::string>& args) {
  std::string path, weights, exponent, prefactor;
  double window[4] = {NAN, NAN, NAN, NAN};  // stress min, max, rate min, max
  std::uint64_t seed = 1;
  CLI::App app("Fit phi_J in eta_r = A (1 - phi/phi_J)^-alpha (alpha = 2, A = 1 unless freed) to a\n"
               "sweep table (lfdemctl sweep table --csv) or a CSV with columns phi, eta_r and\n"
               "optionally eta_r_se. Points with errors are weighted by 1/eta_r_se^2; the\n"
               "standard error comes from the curvature of chi2 and from a seeded parametric\n"
               "bootstrap. Exit status: 0 success, 2 bad usage or bad input.",
               "lfdem fit-jamming");
  app.add_option("FILE.csv", path, "a sweep table, or a CSV with columns phi, eta_r[, eta_r_se]")
      ->required();
  const char* names[4] = {"--stress-min", "--stress-max", "--rate-min", "--rate-max"};
  const char* helps[4] = {"sweep table: lowest measured shear_stress_mean (sigma0) fitted",
                          "sweep table: highest measured shear_stress_mean (sigma0) fitted",
                          "sweep table: lowest measured shear_rate_mean (gamma0_dot) fitted",
                          "sweep table: highest measured shear_rate_mean (gamma0_dot) fitted"};
  for (int i = 0; i < 4; ++i)
    app.add_option(names[i], window[i], helps[i])->check(finite_number())->type_name("X");
  app.add_option("--weights", weights,
                 "se: by 1/eta_r_se^2; none: unweighted (the paper's method); default: se when "
                 "every point has an error")
      ->check(CLI::IsMember({"se", "none"}));
  app.add_option("--exponent", exponent, "alpha: 'fit' or a number > 0 (default 2)")
      ->type_name("fit|X");
  app.add_option("--prefactor", prefactor, "A: 'fit' or a number > 0 (default 1)")
      ->type_name("fit|X");
  app.add_option("--seed", seed, "the bootstrap's seed (default 1)")->check(non_negative_integer());
  if (const std::optional<int> rc = parse_command_line(app, args)) return *rc;

  analysis::JammingFitOptions options;
  options.weights = *weights_flag(weights);
  options.seed = seed;
  if (!exponent.empty()) {
    const auto v = fixed_or_free(exponent, options.fit_exponent);
    if (!v) return input_error("--exponent: '" + exponent + "' is neither fit nor a number > 0");
    if (!options.fit_exponent) options.exponent = *v;
  }
  if (!prefactor.empty()) {
    const auto v = fixed_or_free(prefactor, options.fit_prefactor);
    if (!v) return input_error("--prefactor: '" + prefactor + "' is neither fit nor a number > 0");
    if (!options.fit_prefactor) options.prefactor = *v;
  }
  const bool by_stress = !std::isnan(window[0]) || !std::isnan(window[1]);
  const bool by_rate = !std::isnan(window[2]) || !std::isnan(window[3]);
  if (by_stress && by_rate)
    return input_error("--rate-min/--rate-max: give a stress window or a rate window, not both");

  std::string error;
  const std::optional<CsvFile> file = read_csv(path, error);
  if (!file) return input_error(error);
  std::vector<analysis::JammingPoint> points;
  std::vector<std::string> where;  // how an error names each point
  std::string source;
  if (is_sweep_table(*file)) {
    const analysis::FlowTableRead read = sweep_points(*file);
    if (!read.ok) return input_error(path + ": " + read.error);
    analysis::FlowWindow w;
    w.by = by_rate ? analysis::FlowWindow::By::kRate : analysis::FlowWindow::By::kStress;
    const double* bounds = by_rate ? window + 2 : window;
    if (!std::isnan(bounds[0])) w.lo = bounds[0];
    if (!std::isnan(bounds[1])) w.hi = bounds[1];
    if (w.lo > w.hi)
      return input_error(std::string(by_rate ? "--rate-min" : "--stress-min") +
                         ": the window's low end exceeds its high end");
    const analysis::PhiGroups groups = analysis::group_by_phi(read.points, w);
    if (groups.points.empty())
      return input_error(path + ": no fitted row of the sweep table has a measured " +
                         analysis::flow_window_name(w.by) + " in the window");
    points = groups.points;
    for (std::size_t g = 0; g < points.size(); ++g) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "the group at phi %.6g", points[g].phi);
      where.push_back(buf);
    }
    char buf[160];
    if (by_stress || by_rate)
      std::snprintf(buf, sizeof buf, "sweep table, measured %s in [%g, %g]",
                    analysis::flow_window_name(w.by), w.lo, w.hi);
    else
      std::snprintf(buf, sizeof buf, "sweep table, all rows");
    source = buf;
  } else {
    if (by_stress || by_rate)
      return input_error(std::string(by_rate ? "--rate-min" : "--stress-min") +
                         ": a window applies to a sweep table only (" + path +
                         " has no column configuration.generate.phi and eta_r_mean)");
    const auto cols = plain_columns(*file, {"phi", "eta_r"}, {"eta_r_se"}, error);
    if (!cols) return input_error(error);
    for (std::size_t r = 0; r < cols->size(); ++r) {
      points.push_back({(*cols)[r][0], (*cols)[r][1], (*cols)[r][2]});
      where.push_back(path + ":" + std::to_string(file->lines[r]));
    }
    source = "phi, eta_r" + std::string(has_column(*file, "eta_r_se") ? ", eta_r_se" : "");
  }

  const analysis::JammingFitOutcome o = analysis::fit_jamming(points, options);
  if (!o.ok) {
    if (o.problem.point == analysis::FitProblem::npos)
      return input_error(path + ": " + o.problem.reason);
    const char* column[3] = {"phi", "eta_r", "eta_r_se"};
    return input_error(where[o.problem.point] + ": column " +
                       column[o.problem.component < 0 ? 1 : o.problem.component] + ": " +
                       o.problem.reason);
  }
  const analysis::JammingFit& f = o.fit;
  std::printf("phi_J = %.5f +- %.5f  (bootstrap +- %.5f; %zu points, %s; weights %s; chi2/dof "
              "%.3g; RSS %.6g)\n",
              f.phi_j, f.std_error, f.bootstrap_std_error, points.size(), source.c_str(),
              analysis::fit_weights_name(f.weights), f.chi2_per_dof, f.rss);
  if (options.fit_exponent) std::printf("alpha = %.4f +- %.4f\n", f.exponent, f.exponent_std_error);
  if (options.fit_prefactor) std::printf("A = %.4f +- %.4f\n", f.prefactor, f.prefactor_std_error);
  std::printf("%10s %12s %12s %12s %12s %10s\n", "phi", "eta_r", "eta_r_se", "law", "residual",
              "residual/se");
  for (std::size_t i = 0; i < points.size(); ++i)
    std::printf("%10.5g %12.6g %12.4g %12.6g %12.4g %10.3g\n", points[i].phi, points[i].eta_r,
                points[i].eta_r_se,
                analysis::jamming_law(points[i].phi, f.phi_j, f.exponent, f.prefactor),
                f.residuals[i], f.normalized_residuals[i]);
  if (!f.warning.empty()) std::printf("warning: %s\n", f.warning.c_str());
  return kExitOk;
}

}  // namespace lfdem::cli
