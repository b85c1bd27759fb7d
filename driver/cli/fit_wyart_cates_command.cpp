// lfdem fit-wyart-cates FILE.csv: the Wyart-Cates fit (lfdem/analysis/wyart_cates.hpp) of every
// point of a sweep table (`lfdemctl sweep table --csv`; its fitted rows at their measured
// shear_stress_mean, with the measured frictional fraction shown beside the fitted f) or of a
// plain CSV with columns phi, sigma, eta_r and optionally eta_r_se. Errors name the line and
// the column.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "args.hpp"
#include "commands.hpp"
#include "fit_input.hpp"
#include "lfdem/analysis/flow_table.hpp"
#include "lfdem/analysis/wyart_cates.hpp"

namespace lfdem::cli {

int fit_wyart_cates_command(const std::vector<std::string>& args) {
  std::string path, weights;
  CLI::App app("Fit phi_J(sigma) = f phi_Jmu + (1 - f) phi_J0, f = exp(-(sigma*/sigma)^beta),\n"
               "eta_r = (1 - phi/phi_J(sigma))^-2 to every point of a sweep table (lfdemctl\n"
               "sweep table --csv) or of a CSV with columns phi, sigma, eta_r[, eta_r_se].\n"
               "Exit status: 0 success, 2 bad usage or bad input.",
               "lfdem fit-wyart-cates");
  app.add_option("FILE.csv", path, "a sweep table, or a CSV with columns phi, sigma, eta_r[, eta_r_se]")
      ->required();
  app.add_option("--weights", weights, "se: by 1/eta_r_se^2; none: unweighted; default: se when "
                                       "every point has an error")
      ->check(CLI::IsMember({"se", "none"}));
  if (const std::optional<int> rc = parse_command_line(app, args)) return *rc;
  auto fail = [](const std::string& m) {
    std::fprintf(stderr, "error: %s\n", m.c_str());
    return kExitUsage;
  };
  std::string error;
  const std::optional<CsvFile> file = read_csv(path, error);
  if (!file) return fail(error);
  std::vector<analysis::FlowPoint> points;
  std::vector<double> f_measured;
  std::vector<std::string> where;
  if (is_sweep_table(*file)) {
    const analysis::FlowTableRead read = sweep_points(*file);
    if (!read.ok) return fail(path + ": " + read.error);
    points = analysis::flow_points(read.points);
    for (const analysis::TablePoint& p : read.points) {
      f_measured.push_back(p.frictional_fraction);
      where.push_back(path + ":" + std::to_string(file->lines[p.row]));
    }
  } else {
    const auto cols = plain_columns(*file, {"phi", "sigma", "eta_r"}, {"eta_r_se"}, error);
    if (!cols) return fail(error);
    for (std::size_t r = 0; r < cols->size(); ++r) {
      const auto& v = (*cols)[r];
      points.push_back({v[0], v[1], v[2], v[3]});
      f_measured.push_back(NAN);
      where.push_back(path + ":" + std::to_string(file->lines[r]));
    }
  }
  const analysis::WyartCatesOutcome o = analysis::fit_wyart_cates(points, *weights_flag(weights));
  if (!o.ok) {
    if (o.problem.point == analysis::FitProblem::npos) return fail(path + ": " + o.problem.reason);
    const char* column[4] = {"phi", "sigma", "eta_r", "eta_r_se"};
    return fail(where[o.problem.point] + ": column " +
                column[o.problem.component < 0 ? 2 : o.problem.component] + ": " +
                o.problem.reason);
  }
  const analysis::WyartCatesFit& f = o.fit;
  const auto& names = analysis::wyart_cates_parameter_names();
  const double values[4] = {f.params.phi_j0, f.params.phi_jmu, f.params.sigma_star, f.params.beta};
  std::printf("Wyart-Cates fit of %zu points (weights %s): chi2/dof %.3g\n", points.size(),
              analysis::fit_weights_name(f.weights), f.chi2_per_dof);
  for (int a = 0; a < 4; ++a)
    std::printf("%-10s = %.6g +- %.3g\n", names[a], values[a], f.std_errors[a]);
  std::printf("correlation %10s %10s %10s %10s\n", names[0], names[1], names[2], names[3]);
  for (int a = 0; a < 4; ++a)
    std::printf("%-11s %10.3f %10.3f %10.3f %10.3f\n", names[a], f.correlation[a][0],
                f.correlation[a][1], f.correlation[a][2], f.correlation[a][3]);
  std::printf("%8s %10s %12s %12s %10s %10s %10s\n", "phi", "sigma", "eta_r", "law",
              "resid/se", "f_fit", "f_measured");
  for (std::size_t i = 0; i < points.size(); ++i)
    std::printf("%8.4g %10.4g %12.6g %12.6g %10.3g %10.3f %10.3f\n", points[i].phi,
                points[i].sigma, points[i].eta_r,
                analysis::wyart_cates_eta(points[i].phi, points[i].sigma, f.params),
                f.normalized_residuals[i],
                analysis::wyart_cates_fraction(points[i].sigma, f.params.sigma_star, f.params.beta),
                f_measured[i]);
  if (!f.warning.empty()) std::printf("warning: %s\n", f.warning.c_str());
  return kExitOk;
}

}  // namespace lfdem::cli
