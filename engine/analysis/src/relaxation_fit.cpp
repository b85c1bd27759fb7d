// y = A exp(-B gamma) + C by variable projection (see relaxation_fit.hpp).
#include "lfdem/analysis/relaxation_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace lfdem::analysis {

namespace {

struct Linear {
  double A = 0, C = 0, rss = 0;
};

// Least squares of y on (exp(-B gamma), 1) for fixed B.
Linear solve_linear(const std::vector<double>& g, const std::vector<double>& y, double B) {
  const double g0 = *std::min_element(g.begin(), g.end());
  double s_ee = 0, s_e = 0, s_ey = 0, s_y = 0;
  const double n = static_cast<double>(g.size());
  // Measured from the window's start so that exp does not overflow for large strains;
  // A is converted back to the origin gamma = 0 at the end.
  std::vector<double> e(g.size());
  for (std::size_t k = 0; k < g.size(); ++k) {
    e[k] = std::exp(-B * (g[k] - g0));
    s_ee += e[k] * e[k];
    s_e += e[k];
    s_ey += e[k] * y[k];
    s_y += y[k];
  }
  Linear out;
  const double det = n * s_ee - s_e * s_e;
  if (!(std::fabs(det) > 1e-300)) {
    out.rss = std::numeric_limits<double>::infinity();
    return out;
  }
  const double a = (n * s_ey - s_e * s_y) / det;
  out.C = (s_y - a * s_e) / n;
  for (std::size_t k = 0; k < g.size(); ++k) {
    const double r = y[k] - a * e[k] - out.C;
    out.rss += r * r;
  }
  out.A = a * std::exp(B * g0);
  return out;
}

}  // namespace

double relaxation_law(double strain, double A, double B, double C) {
  return A * std::exp(-B * strain) + C;
}

RelaxationFitOutcome fit_relaxation(const std::vector<double>& strain, const std::vector<double>& value) {
  RelaxationFitOutcome out;
  const std::size_t n = std::min(strain.size(), value.size());
  if (n < 4) {
    out.problem.reason = "needs at least 4 points (the law has 3 parameters), got " + std::to_string(n);
    return out;
  }
  std::set<double> distinct;
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(strain[k])) {
      out.problem = {k, 0, "strain is not finite"};
      return out;
    }
    if (!std::isfinite(value[k])) {
      out.problem = {k, 1, "value is not finite"};
      return out;
    }
    distinct.insert(strain[k]);
  }
  if (distinct.size() < 3) {
    out.problem.reason = "needs at least 3 distinct strains, got " + std::to_string(distinct.size());
    return out;
  }
  const std::vector<double> g(strain.begin(), strain.begin() + n), y(value.begin(), value.begin() + n);
  const double span = *distinct.rbegin() - *distinct.begin();
  const double lo = std::log(1e-3 / span), hi = std::log(1e3 / span);
  const int grid = 200;
  auto rss_at = [&](double logB) { return solve_linear(g, y, std::exp(logB)).rss; };
  int best = 0;
  double best_rss = rss_at(lo);
  for (int k = 1; k <= grid; ++k) {
    const double r = rss_at(lo + (hi - lo) * k / grid);
    if (r < best_rss) {
      best_rss = r;
      best = k;
    }
  }
  double a = lo + (hi - lo) * std::max(0, best - 1) / grid;
  double b = lo + (hi - lo) * std::min(grid, best + 1) / grid;
  const double phi = 0.5 * (std::sqrt(5.0) - 1);
  double c = b - phi * (b - a), d = a + phi * (b - a);
  double fc = rss_at(c), fd = rss_at(d);
  for (int it = 0; it < 200 && b - a > 1e-12; ++it) {
    if (fc < fd) {
      b = d, d = c, fd = fc;
      c = b - phi * (b - a), fc = rss_at(c);
    } else {
      a = c, c = d, fc = fd;
      d = a + phi * (b - a), fd = rss_at(d);
    }
  }
  const double B = std::exp(0.5 * (a + b));
  const Linear lin = solve_linear(g, y, B);
  RelaxationFit& f = out.fit;
  f.A = lin.A, f.B = B, f.C = lin.C, f.rss = lin.rss, f.points = n;
  f.bounded = best > 0 && best < grid;
  // J^T J of the model in (A, B, C), inverted by cofactors (3x3, symmetric).
  double M[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
  for (std::size_t k = 0; k < n; ++k) {
    const double e = std::exp(-B * g[k]);
    const double J[3] = {e, -f.A * g[k] * e, 1.0};
    for (int r = 0; r < 3; ++r)
      for (int s = 0; s < 3; ++s) M[r][s] += J[r] * J[s];
  }
  const double c00 = M[1][1] * M[2][2] - M[1][2] * M[2][1];
  const double c11 = M[0][0] * M[2][2] - M[0][2] * M[2][0];
  const double c22 = M[0][0] * M[1][1] - M[0][1] * M[1][0];
  const double det = M[0][0] * c00 - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                     M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
  const double s2 = lin.rss / static_cast<double>(n - 3);
  if (std::fabs(det) > 0 && std::isfinite(det)) {
    f.se_A = std::sqrt(std::max(0.0, s2 * c00 / det));
    f.se_B = std::sqrt(std::max(0.0, s2 * c11 / det));
    f.se_C = std::sqrt(std::max(0.0, s2 * c22 / det));
  }
  out.ok = true;
  return out;
}

}  // namespace lfdem::analysis
