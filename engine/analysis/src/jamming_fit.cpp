// Least-squares fit of phi_J in eta_r = (1 - phi/phi_J)^(-2) (jamming_fit.hpp).
#include "lfdem/analysis/jamming_fit.hpp"

#include <algorithm>
#include <cmath>

namespace lfdem::analysis {
namespace {

constexpr int kGrid = 4000;       // cells of the scan over the bracket
constexpr int kGoldenSteps = 200; // refinement to machine precision on any bracket

double rss_at(const std::vector<JammingPoint>& pts, double phi_j) {
  double s = 0;
  for (const auto& p : pts) {
    const double r = p.eta_r - jamming_law(p.phi, phi_j);
    s += r * r;
  }
  return s;
}

// d^2 RSS / d phi_j^2 at phi_j: 2 sum (m'^2 - r m''), m the law, r = eta_r - m.
double rss_curvature(const std::vector<JammingPoint>& pts, double phi_j) {
  double c = 0;
  for (const auto& p : pts) {
    const double x = 1 - p.phi / phi_j;  // > 0 inside the bracket
    const double m = 1 / (x * x);
    const double dm = -2 * p.phi / (phi_j * phi_j) / (x * x * x);
    const double d2m = 6 * p.phi * p.phi / std::pow(phi_j, 4) / std::pow(x, 4) +
                       4 * p.phi / std::pow(phi_j, 3) / (x * x * x);
    c += 2 * (dm * dm - (p.eta_r - m) * d2m);
  }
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

double jamming_law(double phi, double phi_j) {
  const double x = 1 - phi / phi_j;
  if (!(x > 0)) return std::numeric_limits<double>::infinity();
  return 1 / (x * x);
}

JammingFitOutcome fit_jamming(const std::vector<JammingPoint>& points) {
  JammingFitOutcome out;
  if (points.size() < 2) {
    out.problem = problem(FitProblem::npos, -1,
                          "at least 2 points are needed, got " + std::to_string(points.size()));
    return out;
  }
  double phi_max = 0, lo = std::numeric_limits<double>::infinity(), hi = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const JammingPoint& p = points[i];
    if (!std::isfinite(p.phi) || p.phi <= 0 || p.phi >= 1) {
      out.problem = problem(i, 0, "phi must be a volume fraction in (0, 1)");
      return out;
    }
    if (!std::isfinite(p.eta_r) || p.eta_r <= 1) {
      out.problem = problem(
          i, 1, "eta_r must be a finite number > 1 (the law gives eta_r > 1 for any phi > 0)");
      return out;
    }
    const double root = p.phi / (1 - 1 / std::sqrt(p.eta_r));
    phi_max = std::max(phi_max, p.phi);
    lo = std::min(lo, root);
    hi = std::max(hi, root);
  }
  bool distinct = false;
  for (const JammingPoint& p : points) distinct = distinct || p.phi != points.front().phi;
  if (!distinct) {
    out.problem = problem(FitProblem::npos, 0,
                          "at least 2 distinct phi are needed, all " +
                              std::to_string(points.size()) + " points have phi " +
                              std::to_string(points.front().phi) +
                              " (one volume fraction does not determine phi_J)");
    return out;
  }
  // The law diverges at phi_max: start the bracket just above it.
  lo = std::max(lo, phi_max * (1 + 1e-12));
  hi = std::max(hi, lo);

  double best = lo, best_rss = rss_at(points, lo);
  const double h = (hi - lo) / kGrid;
  for (int k = 1; k <= kGrid && h > 0; ++k) {
    const double x = lo + h * k;
    const double f = rss_at(points, x);
    if (f < best_rss) {
      best_rss = f;
      best = x;
    }
  }
  if (h > 0) {
    double a = std::max(lo, best - h), b = std::min(hi, best + h);
    const double g = 0.5 * (std::sqrt(5.0) - 1);
    double c = b - g * (b - a), d = a + g * (b - a);
    double fc = rss_at(points, c), fd = rss_at(points, d);
    for (int it = 0; it < kGoldenSteps && b - a > 1e-15 * b; ++it) {
      if (fc < fd) {
        b = d;
        d = c;
        fd = fc;
        c = b - g * (b - a);
        fc = rss_at(points, c);
      } else {
        a = c;
        c = d;
        fc = fd;
        d = a + g * (b - a);
        fd = rss_at(points, d);
      }
    }
    const double mid = 0.5 * (a + b);
    const double fm = rss_at(points, mid);
    if (fm < best_rss) {
      best = mid;
      best_rss = fm;
    }
  }

  JammingFit& fit = out.fit;
  fit.phi_j = best;
  fit.rss = best_rss;
  for (const auto& p : points) fit.residuals.push_back(p.eta_r - jamming_law(p.phi, best));
  const double sigma2 = best_rss / static_cast<double>(points.size() - 1);
  const double curv = rss_curvature(points, best);
  fit.std_error = curv > 0 ? std::sqrt(2 * sigma2 / curv) : JammingFit::kNaN;
  if (fit.phi_j >= 1)
    fit.warning = "phi_J = " + std::to_string(fit.phi_j) +
                  " is not a volume fraction (>= 1): the points do not follow the law near "
                  "jamming; do not use this phi_J";
  out.ok = true;
  return out;
}

}  // namespace lfdem::analysis
