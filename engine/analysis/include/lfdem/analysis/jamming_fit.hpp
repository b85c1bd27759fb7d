// The jamming-fraction fit of the seed paper's Eq. 1: eta_r = A (1 - phi/phi_J)^(-alpha), with
// phi_J free and, by default, alpha = 2 and A = 1 fixed (either may be freed: the paper asks
// whether alpha is 2 or 3/2). Pure functions; thread-safe. phi is a volume fraction, eta_r the
// relative viscosity (dimensionless, solvent included), eta_r_se its standard error.
//
// Weights. With weights kStdError each point counts as 1/eta_r_se^2 (chi2 = sum of squared
// residuals in units of the points' errors); with kNone all count alike, which is the paper's
// method (least squares on eta_r itself, so the points nearest jamming weigh most). kAuto picks
// kStdError when every point has an error and kNone when none has; a mix is refused.
//
// Method. For each point alone the law has the exact root
// phi_J,i = phi_i / (1 - (A/eta_i)^(1/alpha)).
// Every model value falls as phi_J grows, so below the smallest root all residuals have one
// sign and above the largest the other: the minimum lies between the two (and above the
// largest phi, where the law is finite). chi2 is scanned on a grid over that bracket and the
// best cell refined by golden-section search. A free alpha or A is then fitted together with
// phi_J by Levenberg-Marquardt from that start.
//
// Errors. std_error is the curvature error: with one free parameter sqrt(2 / chi2''(phi_J))
// (chi2'' analytic, residual term included), with more the Gauss-Newton (J^T W J)^-1. Under
// kNone chi2 is RSS / sigma^2 with sigma^2 = RSS / (n - k) the scatter about the law (k free
// parameters), as the paper's error. bootstrap_std_error is the standard deviation of phi_J
// over `bootstrap_draws` refits of the fitted law plus Gaussian noise of each point's error
// (kNone: sigma), drawn from a generator seeded with `seed`, so the figure is reproducible.
// chi2_per_dof = chi2 / (n - k); near 1 the errors describe the scatter, well above 1 the law
// or the errors are wrong and std_error understates the uncertainty.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace lfdem::analysis {

struct JammingPoint {
  double phi = 0;    // volume fraction, in (0, 1)
  double eta_r = 0;  // relative viscosity, > 0
  double eta_r_se = std::numeric_limits<double>::quiet_NaN();  // its standard error; NaN: none
};

enum class FitWeights { kAuto, kStdError, kNone };
const char* fit_weights_name(FitWeights w);  // "se" | "none" ("auto" for kAuto)

struct JammingFitOptions {
  FitWeights weights = FitWeights::kAuto;
  bool fit_exponent = false;  // alpha free
  double exponent = 2;        // alpha when fixed, > 0
  bool fit_prefactor = false; // A free
  double prefactor = 1;       // A when fixed, > 0
  int bootstrap_draws = 200;  // 0: no bootstrap (bootstrap_std_error NaN)
  std::uint64_t seed = 1;     // of the bootstrap's generator
};

// What eta_r must exceed for the law to have a phi_J: the prefactor A when it is fixed (A = 1
// by default: eta_r > 1), 0 when it is fitted.
double jamming_eta_floor(const JammingFitOptions& o);

struct JammingFit {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  FitWeights weights = FitWeights::kNone;  // the weighting used (never kAuto)
  double phi_j = kNaN;
  double std_error = kNaN;            // curvature error of phi_j
  double bootstrap_std_error = kNaN;  // parametric-bootstrap error of phi_j
  double exponent = 2, exponent_std_error = kNaN;    // error NaN when fixed
  double prefactor = 1, prefactor_std_error = kNaN;  // error NaN when fixed
  double rss = kNaN;           // sum of squared residuals (unweighted) at the fit
  double chi2 = kNaN;          // weighted sum (kNone: RSS / sigma^2 = n - k)
  int dof = 0;                 // n - free parameters
  double chi2_per_dof = kNaN;  // kNone: 1 by construction unless RSS = 0 (then NaN)
  std::vector<double> residuals;             // eta_r - law, one per point, input order
  std::vector<double> normalized_residuals;  // residual / eta_r_se (kNone: / sigma)
  // Non-empty when the fit is not physical: phi_j >= 1 is no volume fraction (points far from
  // jamming, or eta_r rising too slowly with phi for the law).
  std::string warning;
};

// Why a fit was refused: point (npos for the set as a whole), component (0 phi, 1 eta_r,
// 2 eta_r_se, -1 none) and a sentence.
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
// A (1 - phi/phi_j)^(-alpha); +inf at or beyond phi_j.
double jamming_law(double phi, double phi_j, double alpha, double prefactor);

// Refuses a phi not in (0, 1), an eta_r not finite or not > prefactor (for the default law:
// eta_r > 1), an eta_r_se not finite and > 0 under kStdError, a mix of points with and
// without errors under kAuto, fewer than 3 points, and fewer distinct phi than free
// parameters + 1 (one volume fraction does not determine phi_J).
JammingFitOutcome fit_jamming(const std::vector<JammingPoint>& points,
                              const JammingFitOptions& options = {});

}  // namespace lfdem::analysis
