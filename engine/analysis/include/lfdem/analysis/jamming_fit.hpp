// The jamming-fraction fit of the seed paper's Eq. 1: eta_r = (1 - phi/phi_J)^(-2), one
// parameter phi_J, least squares on eta_r itself (absolute residuals, as the paper does, so the
// points nearest jamming weigh most). Pure functions; thread-safe. phi is a volume fraction,
// eta_r the relative viscosity (dimensionless, solvent included).
//
// Method. For each point alone the law has the exact root phi_J,i = phi_i / (1 - eta_i^(-1/2)).
// Every model value falls as phi_J grows, so below the smallest root all residuals have one
// sign and above the largest the other: the least-squares minimum lies between the two (and
// above the largest phi, where the law is finite). The residual sum of squares is scanned on a
// grid over that bracket and the best cell refined by golden-section search, which needs no
// derivative and cannot step out of the bracket.
//
// Error. sigma^2 = RSS / (n - 1) estimates the scatter of eta_r about the law, and
// SE(phi_J) = sqrt(2 sigma^2 / RSS''(phi_J)), the curvature taken analytically at the minimum
// (RSS'' / 2 is the Gauss-Newton J^T J plus the residuals' own curvature term). With two
// points on the law, RSS = 0 and the error is 0.
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace lfdem::analysis {

struct JammingPoint {
  double phi = 0;    // volume fraction, in (0, 1)
  double eta_r = 0;  // relative viscosity, > 1
};

struct JammingFit {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double phi_j = kNaN;
  double std_error = kNaN;
  double rss = kNaN;               // sum of squared residuals at phi_j
  std::vector<double> residuals;   // eta_r - (1 - phi/phi_j)^(-2), one per point, input order
  // Non-empty when the fit is not physical: phi_j >= 1 is no volume fraction (points far from
  // jamming, or eta_r rising too slowly with phi for the law).
  std::string warning;
};

// Why a fit was refused: point (npos for the set as a whole), component (0 phi, 1 eta_r, -1
// none) and a sentence.
struct FitProblem {
  static constexpr std::size_t npos = static_cast<std::size_t>(-1);
  std::size_t point = npos;
  int component = -1;
  std::string reason;
};

struct JammingFitOutcome {
  bool ok = false;
  JammingFit fit;      // when ok
  FitProblem problem;  // when !ok
};

// The law itself: (1 - phi/phi_j)^(-2); +inf at or beyond phi_j.
double jamming_law(double phi, double phi_j);

// Refuses fewer than 2 points, fewer than 2 distinct phi (one volume fraction does not
// determine phi_J: any eta_r there has its own exact root), a phi not in (0, 1), an eta_r not
// finite or not > 1.
JammingFitOutcome fit_jamming(const std::vector<JammingPoint>& points);

}  // namespace lfdem::analysis
