// Weighted fit of phi_J in eta_r = A (1 - phi/phi_J)^(-alpha) (jamming_fit.hpp).
#include "lfdem/analysis/jamming_fit.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "least_squares.hpp"

namespace lfdem::analysis {
namespace {

constexpr int kGrid = 4000;           // cells of the scan over the bracket
constexpr int kBootstrapGrid = 400;   // a coarser scan for the bootstrap's refits
constexpr int kGoldenSteps = 200;     // refinement to machine precision on any bracket

struct Law {
  double alpha = 2, prefactor = 1;
};

// The data as the fit sees them: y, and the error s of each point (1 under kNone).
struct Data {
  std::vector<double> phi, y, s;
};

double chi2_at(const Data& d, const Law& law, double phi_j) {
  double c = 0;
  for (std::size_t i = 0; i < d.y.size(); ++i) {
    const double r = (d.y[i] - jamming_law(d.phi[i], phi_j, law.alpha, law.prefactor)) / d.s[i];
    c += r * r;
  }
  return c;
}

// d^2 chi2 / d phi_j^2: 2 sum w (m'^2 - r m''), m = A x^-a, x = 1 - phi/phi_j.
double chi2_curvature(const Data& d, const Law& law, double phi_j) {
  double c = 0;
  const double a = law.alpha, A = law.prefactor;
  for (std::size_t i = 0; i < d.y.size(); ++i) {
    const double phi = d.phi[i];
    const double x = 1 - phi / phi_j;
    const double dx = phi / (phi_j * phi_j), d2x = -2 * phi / (phi_j * phi_j * phi_j);
    const double m = A * std::pow(x, -a);
    const double dm = -a * A * std::pow(x, -a - 1) * dx;
    const double d2m = a * (a + 1) * A * std::pow(x, -a - 2) * dx * dx -
                       a * A * std::pow(x, -a - 1) * d2x;
    const double w = 1 / (d.s[i] * d.s[i]);
    c += 2 * w * (dm * dm - (d.y[i] - m) * d2m);
  }
  return c;
}

// The one-parameter minimum over phi_j: scan the bracket of the single-point roots, refine by
// golden section.
double scan_phi_j(const Data& d, const Law& law, int grid) {
  double phi_max = 0, lo = std::numeric_limits<double>::infinity(), hi = 0;
  for (std::size_t i = 0; i < d.y.size(); ++i) {
    phi_max = std::max(phi_max, d.phi[i]);
    if (d.y[i] > law.prefactor) {
      const double root = d.phi[i] / (1 - std::pow(law.prefactor / d.y[i], 1 / law.alpha));
      lo = std::min(lo, root);
      hi = std::max(hi, root);
    }
  }
  lo = std::max(std::isfinite(lo) ? lo : 0.0, phi_max * (1 + 1e-12));
  hi = std::max(hi, lo);
  if (hi == lo && hi < 2 * phi_max) hi = 2 * phi_max;  // no root at all (bootstrap draws)
  double best = lo, best_f = chi2_at(d, law, lo);
  const double h = (hi - lo) / grid;
  for (int k = 1; k <= grid && h > 0; ++k) {
    const double x = lo + h * k;
    const double f = chi2_at(d, law, x);
    if (f < best_f) best_f = f, best = x;
  }
  if (h > 0) {
    double a = std::max(lo, best - h), b = std::min(hi, best + h);
    const double g = 0.5 * (std::sqrt(5.0) - 1);
    double c = b - g * (b - a), e = a + g * (b - a);
    double fc = chi2_at(d, law, c), fe = chi2_at(d, law, e);
    for (int it = 0; it < kGoldenSteps && b - a > 1e-15 * b; ++it) {
      if (fc < fe) {
        b = e, e = c, fe = fc, c = b - g * (b - a), fc = chi2_at(d, law, c);
      } else {
        a = c, c = e, fc = fe, e = a + g * (b - a), fe = chi2_at(d, law, e);
      }
    }
    const double mid = 0.5 * (a + b);
    if (chi2_at(d, law, mid) < best_f) best = mid;
  }
  return best;
}

struct Core {
  double phi_j = 0;
  Law law;
  std::vector<std::vector<double>> cov;  // over the free parameters, unscaled (J^T W J)^-1
  double curvature_se = JammingFit::kNaN;  // one free parameter: sqrt(2 / chi2'')
};

// The fit proper on valid data.
Core fit_core(const Data& d, const JammingFitOptions& o, int grid) {
  Core c;
  c.law = {o.exponent, o.prefactor};
  c.phi_j = scan_phi_j(d, c.law, grid);
  if (!o.fit_exponent && !o.fit_prefactor) {
    const double curv = chi2_curvature(d, c.law, c.phi_j);
    c.curvature_se = curv > 0 ? std::sqrt(2 / curv) : JammingFit::kNaN;
    return c;
  }
  // Free parameters in order: phi_j, then alpha, then A.
  const bool fa = o.fit_exponent, fA = o.fit_prefactor;
  detail::Model model = [&](const std::vector<double>& p) {
    const double alpha = fa ? p[1] : o.exponent;
    const double A = fA ? p[fa ? 2 : 1] : o.prefactor;
    std::vector<double> m(d.y.size());
    for (std::size_t i = 0; i < m.size(); ++i)
      m[i] = alpha > 0 && A > 0 ? jamming_law(d.phi[i], p[0], alpha, A)
                                : std::numeric_limits<double>::infinity();
    return m;
  };
  std::vector<double> p0 = {c.phi_j}, step = {1e-7 * c.phi_j};
  if (fa) p0.push_back(o.exponent), step.push_back(1e-6 * o.exponent);
  if (fA) p0.push_back(o.prefactor), step.push_back(1e-6 * o.prefactor);
  const detail::LsqResult r = detail::levenberg_marquardt(model, d.y, d.s, p0, step);
  c.phi_j = r.p[0];
  if (fa) c.law.alpha = r.p[1];
  if (fA) c.law.prefactor = r.p[fa ? 2 : 1];
  c.cov = r.cov;
  return c;
}

FitProblem problem(std::size_t point, int component, std::string reason) {
  FitProblem p;
  p.point = point;
  p.component = component;
  p.reason = std::move(reason);
  return p;
}

}  // namespace

double jamming_eta_floor(const JammingFitOptions& o) { return o.fit_prefactor ? 0.0 : o.prefactor; }

const char* fit_weights_name(FitWeights w) {
  switch (w) {
    case FitWeights::kStdError: return "se";
    case FitWeights::kNone: return "none";
    case FitWeights::kAuto: break;
  }
  return "auto";
}

double jamming_law(double phi, double phi_j) { return jamming_law(phi, phi_j, 2, 1); }

double jamming_law(double phi, double phi_j, double alpha, double prefactor) {
  const double x = 1 - phi / phi_j;
  if (!(x > 0)) return std::numeric_limits<double>::infinity();
  return alpha == 2 ? prefactor / (x * x) : prefactor * std::pow(x, -alpha);
}

JammingFitOutcome fit_jamming(const std::vector<JammingPoint>& points,
                              const JammingFitOptions& o) {
  JammingFitOutcome out;
  const double floor = jamming_eta_floor(o);
  std::size_t with_se = 0, first_without = FitProblem::npos, first_with = FitProblem::npos;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const JammingPoint& p = points[i];
    if (!std::isfinite(p.phi) || p.phi <= 0 || p.phi >= 1) {
      out.problem = problem(i, 0, "phi must be a volume fraction in (0, 1)");
      return out;
    }
    if (!std::isfinite(p.eta_r) || p.eta_r <= floor) {
      out.problem = problem(
          i, 1, o.fit_prefactor ? "eta_r must be a finite number > 0"
                : o.prefactor == 1
                    ? "eta_r must be a finite number > 1 (the law gives eta_r > 1 for any phi > 0)"
                    : "eta_r must be a finite number > the prefactor (the law gives eta_r > A "
                      "for any phi > 0)");
      return out;
    }
    const bool has = !std::isnan(p.eta_r_se);
    if (has && !(std::isfinite(p.eta_r_se) && p.eta_r_se > 0)) {
      out.problem = problem(i, 2, "eta_r_se must be a finite number > 0 (the point's weight is "
                                  "1/eta_r_se^2)");
      return out;
    }
    if (has) {
      ++with_se;
      if (first_with == FitProblem::npos) first_with = i;
    } else if (first_without == FitProblem::npos) {
      first_without = i;
    }
  }
  FitWeights weights = o.weights;
  if (weights == FitWeights::kAuto) {
    if (with_se != 0 && with_se != points.size()) {
      out.problem = problem(first_without, 2,
                            "eta_r_se is missing here but given for point " +
                                std::to_string(first_with) +
                                ": give every point an error (weights se) or none (weights none)");
      return out;
    }
    weights = with_se == points.size() && !points.empty() ? FitWeights::kStdError
                                                          : FitWeights::kNone;
  }
  if (weights == FitWeights::kStdError && first_without != FitProblem::npos) {
    out.problem = problem(first_without, 2,
                          "eta_r_se is needed for weights se (or ask for weights none)");
    return out;
  }
  const int k = 1 + (o.fit_exponent ? 1 : 0) + (o.fit_prefactor ? 1 : 0);
  if (points.size() < 3) {
    out.problem = problem(FitProblem::npos, -1,
                          "at least 3 points are needed, got " + std::to_string(points.size()) +
                              " (with fewer the fit has no degree of freedom to judge it by)");
    return out;
  }
  std::set<double> distinct;
  for (const JammingPoint& p : points) distinct.insert(p.phi);
  if (static_cast<int>(distinct.size()) < k + 1) {
    out.problem = problem(
        FitProblem::npos, 0,
        "at least " + std::to_string(k + 1) + " distinct phi are needed for " +
            std::to_string(k) + " free parameter" + (k > 1 ? "s" : "") + ", the " +
            std::to_string(points.size()) + " points have " + std::to_string(distinct.size()) +
            (distinct.size() == 1 ? " (one volume fraction does not determine phi_J)" : ""));
    return out;
  }

  Data d;
  for (const JammingPoint& p : points) {
    d.phi.push_back(p.phi);
    d.y.push_back(p.eta_r);
    d.s.push_back(weights == FitWeights::kStdError ? p.eta_r_se : 1.0);
  }
  const Core c = fit_core(d, o, kGrid);
  JammingFit& fit = out.fit;
  fit.weights = weights;
  fit.phi_j = c.phi_j;
  fit.exponent = c.law.alpha;
  fit.prefactor = c.law.prefactor;
  fit.dof = static_cast<int>(points.size()) - k;
  fit.rss = 0;
  double chi2 = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double r = d.y[i] - jamming_law(d.phi[i], c.phi_j, c.law.alpha, c.law.prefactor);
    fit.residuals.push_back(r);
    fit.rss += r * r;
    chi2 += r * r / (d.s[i] * d.s[i]);
  }
  // Under kNone the points' common error is estimated from the scatter: sigma^2 = RSS/dof.
  const double sigma2 = weights == FitWeights::kNone ? fit.rss / fit.dof : 1.0;
  fit.chi2 = weights == FitWeights::kNone ? (sigma2 > 0 ? chi2 / sigma2 : JammingFit::kNaN) : chi2;
  fit.chi2_per_dof = fit.chi2 / fit.dof;
  for (std::size_t i = 0; i < points.size(); ++i)
    fit.normalized_residuals.push_back(
        weights == FitWeights::kNone
            ? (sigma2 > 0 ? fit.residuals[i] / std::sqrt(sigma2) : JammingFit::kNaN)
            : fit.residuals[i] / d.s[i]);
  if (k == 1) {
    fit.std_error = std::sqrt(sigma2) * c.curvature_se;
  } else if (!c.cov.empty()) {
    auto se = [&](std::size_t j) { return std::sqrt(sigma2 * c.cov[j][j]); };
    fit.std_error = se(0);
    if (o.fit_exponent) fit.exponent_std_error = se(1);
    if (o.fit_prefactor) fit.prefactor_std_error = se(o.fit_exponent ? 2 : 1);
  }

  if (o.bootstrap_draws > 0) {
    std::mt19937_64 rng(o.seed);
    std::normal_distribution<double> unit(0, 1);
    std::vector<double> law(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
      law[i] = jamming_law(d.phi[i], c.phi_j, c.law.alpha, c.law.prefactor);
    const double scale = std::sqrt(sigma2);
    double sum = 0, sum2 = 0;
    int n = 0;
    for (int b = 0; b < o.bootstrap_draws; ++b) {
      Data db = d;
      for (std::size_t i = 0; i < points.size(); ++i) db.y[i] = law[i] + scale * d.s[i] * unit(rng);
      JammingFitOptions ob = o;
      ob.exponent = c.law.alpha;
      ob.prefactor = c.law.prefactor;
      const double pj = fit_core(db, ob, kBootstrapGrid).phi_j;
      if (!std::isfinite(pj)) continue;
      sum += pj, sum2 += pj * pj, ++n;
    }
    if (n > 1) {
      const double mean = sum / n;
      fit.bootstrap_std_error = std::sqrt(std::max(0.0, (sum2 - n * mean * mean) / (n - 1)));
    }
  }
  if (fit.phi_j >= 1)
    fit.warning = "phi_J = " + std::to_string(fit.phi_j) +
                  " is not a volume fraction (>= 1): the points do not follow the law near "
                  "jamming; do not use this phi_J";
  out.ok = true;
  return out;
}

}  // namespace lfdem::analysis
