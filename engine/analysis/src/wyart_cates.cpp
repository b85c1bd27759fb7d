// The Wyart-Cates fit over a sweep (wyart_cates.hpp).
#include "lfdem/analysis/wyart_cates.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "least_squares.hpp"

namespace lfdem::analysis {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

FitProblem problem(std::size_t point, int component, std::string reason) {
  FitProblem p;
  p.point = point;
  p.component = component;
  p.reason = std::move(reason);
  return p;
}

WyartCatesParams from_q(const std::vector<double>& q) {
  return {q[0], q[1], std::exp(q[2]), std::exp(q[3])};
}

}  // namespace

const std::array<const char*, 4>& wyart_cates_parameter_names() {
  static const std::array<const char*, 4> kNames = {"phi_j0", "phi_jmu", "sigma_star", "beta"};
  return kNames;
}

double wyart_cates_fraction(double sigma, double sigma_star, double beta) {
  return std::exp(-std::pow(sigma_star / sigma, beta));
}

double wyart_cates_phi_j(double sigma, const WyartCatesParams& p) {
  const double f = wyart_cates_fraction(sigma, p.sigma_star, p.beta);
  return f * p.phi_jmu + (1 - f) * p.phi_j0;
}

double wyart_cates_eta(double phi, double sigma, const WyartCatesParams& p) {
  const double x = 1 - phi / wyart_cates_phi_j(sigma, p);
  return x > 0 ? 1 / (x * x) : kInf;
}

WyartCatesOutcome fit_wyart_cates(const std::vector<FlowPoint>& points, FitWeights weights) {
  WyartCatesOutcome out;
  std::size_t with_se = 0, first_without = FitProblem::npos;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const FlowPoint& p = points[i];
    if (!std::isfinite(p.phi) || p.phi <= 0 || p.phi >= 1) {
      out.problem = problem(i, 0, "phi must be a volume fraction in (0, 1)");
      return out;
    }
    if (!std::isfinite(p.sigma) || p.sigma <= 0) {
      out.problem = problem(i, 1, "sigma must be a finite stress > 0");
      return out;
    }
    if (!std::isfinite(p.eta_r) || p.eta_r <= 1) {
      out.problem = problem(
          i, 2, "eta_r must be a finite number > 1 (the law gives eta_r > 1 for any phi > 0)");
      return out;
    }
    const bool has = !std::isnan(p.eta_r_se);
    if (has && !(std::isfinite(p.eta_r_se) && p.eta_r_se > 0)) {
      out.problem = problem(i, 3, "eta_r_se must be a finite number > 0 (the point's weight is "
                                  "1/eta_r_se^2)");
      return out;
    }
    if (has) ++with_se;
    else if (first_without == FitProblem::npos) first_without = i;
  }
  if (weights == FitWeights::kAuto) {
    if (with_se != 0 && with_se != points.size()) {
      out.problem = problem(first_without, 3,
                            "eta_r_se is missing here but given for other points: give every "
                            "point an error (weights se) or none (weights none)");
      return out;
    }
    weights = with_se == points.size() && !points.empty() ? FitWeights::kStdError
                                                          : FitWeights::kNone;
  }
  if (weights == FitWeights::kStdError && first_without != FitProblem::npos) {
    out.problem = problem(first_without, 3,
                          "eta_r_se is needed for weights se (or ask for weights none)");
    return out;
  }
  if (points.size() < 5) {
    out.problem = problem(FitProblem::npos, -1,
                          "at least 5 points are needed for the 4 parameters, got " +
                              std::to_string(points.size()));
    return out;
  }
  std::set<double> phis, sigmas;
  for (const FlowPoint& p : points) phis.insert(p.phi), sigmas.insert(p.sigma);
  // Measured stresses of one imposed stress differ in their last digits: stresses within a
  // relative 1e-6 of the previous one count as one.
  std::vector<double> levels;  // one stress per group
  double last = 0;
  for (double v : sigmas) {
    if (levels.empty() || v > last * (1 + 1e-6)) levels.push_back(v);
    last = v;
  }
  const std::size_t distinct_sigma = levels.size();
  if (phis.size() < 2) {
    out.problem = problem(FitProblem::npos, 0,
                          "at least 2 distinct phi are needed, the points have " +
                              std::to_string(phis.size()));
    return out;
  }
  if (distinct_sigma < 4) {
    out.problem = problem(FitProblem::npos, 1,
                          "at least 4 distinct sigma are needed to place sigma* and beta "
                          "between the two jamming fractions, the points have " +
                              std::to_string(distinct_sigma));
    return out;
  }

  std::vector<double> y, s;
  double root_lo = kInf, root_hi = 0, phi_max = 0;
  for (const FlowPoint& p : points) {
    y.push_back(p.eta_r);
    s.push_back(weights == FitWeights::kStdError ? p.eta_r_se : 1.0);
    const double root = p.phi / (1 - 1 / std::sqrt(p.eta_r));
    root_lo = std::min(root_lo, root);
    root_hi = std::max(root_hi, root);
    phi_max = std::max(phi_max, p.phi);
  }
  detail::Model model = [&](const std::vector<double>& q) {
    const WyartCatesParams wp = from_q(q);
    std::vector<double> m(points.size());
    for (std::size_t i = 0; i < m.size(); ++i)
      m[i] = wp.phi_j0 > 0 && wp.phi_jmu > 0 ? wyart_cates_eta(points[i].phi, points[i].sigma, wp)
                                             : kInf;
    return m;
  };
  // Starts: sigma* at and between the stresses (and a decade beyond each end), three betas.
  std::vector<double> ln_sigma;
  for (double v : levels) ln_sigma.push_back(std::log(v));
  std::vector<double> starts;
  starts.push_back(ln_sigma.front() - std::log(10.0));
  for (std::size_t i = 0; i < ln_sigma.size(); ++i) {
    starts.push_back(ln_sigma[i]);
    if (i + 1 < ln_sigma.size()) starts.push_back(0.5 * (ln_sigma[i] + ln_sigma[i + 1]));
  }
  starts.push_back(ln_sigma.back() + std::log(10.0));
  detail::LsqResult best;
  best.chi2 = kInf;
  const std::vector<double> step = {1e-7, 1e-7, 1e-6, 1e-6};
  for (double ls : starts)
    for (double b : {0.5, 1.0, 2.0}) {
      std::vector<double> q0 = {std::max(root_hi, phi_max * 1.001), root_lo, ls, std::log(b)};
      if (!std::isfinite(detail::weighted_chi2(model, y, s, q0))) {
        // phi_Jmu at the smallest root may jam a point: start it at the largest too.
        q0[1] = q0[0];
        if (!std::isfinite(detail::weighted_chi2(model, y, s, q0))) continue;
      }
      const detail::LsqResult r = detail::levenberg_marquardt(model, y, s, q0, step, 300);
      if (r.chi2 < best.chi2) best = r;
    }
  WyartCatesFit& fit = out.fit;
  fit.weights = weights;
  fit.dof = static_cast<int>(points.size()) - 4;
  if (!std::isfinite(best.chi2)) {
    out.problem = problem(FitProblem::npos, -1, "no start of the fit gave a finite chi2");
    return out;
  }
  fit.params = from_q(best.p);
  const std::vector<double> m = model(best.p);
  fit.rss = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    fit.residuals.push_back(y[i] - m[i]);
    fit.rss += (y[i] - m[i]) * (y[i] - m[i]);
  }
  const double sigma2 = weights == FitWeights::kNone ? fit.rss / fit.dof : 1.0;
  fit.chi2 = weights == FitWeights::kNone ? (sigma2 > 0 ? best.chi2 / sigma2 : WyartCatesFit::kNaN)
                                          : best.chi2;
  fit.chi2_per_dof = fit.chi2 / fit.dof;
  for (std::size_t i = 0; i < points.size(); ++i)
    fit.normalized_residuals.push_back(sigma2 > 0 ? fit.residuals[i] / (s[i] * std::sqrt(sigma2))
                                                  : WyartCatesFit::kNaN);
  for (auto& row : fit.correlation) row.fill(WyartCatesFit::kNaN);
  if (!best.cov.empty()) {
    // d(phi_j0, phi_jmu, sigma*, beta) / d(q): diag(1, 1, sigma*, beta).
    const double scale[4] = {1, 1, fit.params.sigma_star, fit.params.beta};
    for (int a = 0; a < 4; ++a)
      fit.std_errors[a] = scale[a] * std::sqrt(std::max(0.0, sigma2 * best.cov[a][a]));
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b)
        fit.correlation[a][b] = best.cov[a][b] / std::sqrt(best.cov[a][a] * best.cov[b][b]);
  }
  if (fit.params.sigma_star < *sigmas.begin() || fit.params.sigma_star > *sigmas.rbegin())
    fit.warning = "sigma* = " + std::to_string(fit.params.sigma_star) +
                  " lies outside the points' stresses: the onset is extrapolated and its error "
                  "is large";
  // A parameter the points do not pin down: a jamming fraction uncertain by more than
  // kLooseJammingError, or sigma* or beta by more than their own value (or no error at all).
  constexpr double kLooseJammingError = 0.05;
  const double value[4] = {fit.params.phi_j0, fit.params.phi_jmu, fit.params.sigma_star, fit.params.beta};
  std::string loose;
  for (int a = 0; a < 4; ++a) {
    const double se = fit.std_errors[a];
    if (std::isfinite(se) && se <= (a < 2 ? kLooseJammingError : std::fabs(value[a]))) continue;
    char item[96];
    std::snprintf(item, sizeof item, "%s%s = %.4g +- %.3g", loose.empty() ? "" : ", ",
                  wyart_cates_parameter_names()[a], value[a], se);
    loose += item;
  }
  if (!loose.empty()) {
    if (!fit.warning.empty()) fit.warning += "; ";
    fit.warning += loose +
                   ": not determined by these points (an error above 0.05 on a jamming fraction, "
                   "or above the value of sigma* or beta); add phi values nearer jamming and "
                   "stresses on both sides of the onset";
  }
  out.ok = true;
  return out;
}

}  // namespace lfdem::analysis
