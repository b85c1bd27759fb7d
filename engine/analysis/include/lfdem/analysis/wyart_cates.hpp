// The Wyart-Cates model of shear thickening fitted to a whole flow-curve sweep at once:
//   phi_J(sigma) = f(sigma) phi_Jmu + (1 - f(sigma)) phi_J0,  f(sigma) = exp(-(sigma*/sigma)^beta),
//   eta_r(phi, sigma) = (1 - phi / phi_J(sigma))^(-2),
// four parameters (phi_J0 the frictionless and phi_Jmu the frictional jamming fraction, sigma*
// the onset stress, beta the sharpness) from every (phi, sigma, eta_r) point. Pure functions;
// thread-safe. sigma is a shear stress in the run's unit sigma0 (any unit works: sigma* comes
// out in the unit of the points' sigma); eta_r and its error are dimensionless.
//
// Weights as for the jamming fit (jamming_fit.hpp: kAuto, kStdError, kNone). Method:
// Levenberg-Marquardt on chi2 over (phi_J0, phi_Jmu, ln sigma*, ln beta) from a grid of starts
// (sigma* at and between the points' stresses, beta 0.5, 1, 2; phi_J0 and phi_Jmu the largest
// and smallest single-point roots phi / (1 - eta_r^-1/2)); the best minimum is kept. Errors:
// the Gauss-Newton covariance (J^T W J)^-1 mapped to (phi_J0, phi_Jmu, sigma*, beta) (kNone:
// scaled by RSS / dof); correlation is that covariance normalised. The stress is taken as
// exact: under rate control its error (small against eta_r's near jamming) is not propagated.
#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "lfdem/analysis/jamming_fit.hpp"

namespace lfdem::analysis {

struct FlowPoint {
  double phi = 0;    // volume fraction, in (0, 1)
  double sigma = 0;  // shear stress, > 0
  double eta_r = 0;  // relative viscosity, > 1
  double eta_r_se = std::numeric_limits<double>::quiet_NaN();  // NaN: none
};

struct WyartCatesParams {
  double phi_j0 = 0, phi_jmu = 0, sigma_star = 0, beta = 0;
};

// The names of the four parameters in the order of std_errors and correlation:
// "phi_j0", "phi_jmu", "sigma_star", "beta".
const std::array<const char*, 4>& wyart_cates_parameter_names();

struct WyartCatesFit {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  FitWeights weights = FitWeights::kNone;
  WyartCatesParams params;
  std::array<double, 4> std_errors{kNaN, kNaN, kNaN, kNaN};
  std::array<std::array<double, 4>, 4> correlation{};  // NaN-filled when singular
  double chi2 = kNaN, chi2_per_dof = kNaN, rss = kNaN;
  int dof = 0;
  std::vector<double> residuals;             // eta_r - model, input order
  std::vector<double> normalized_residuals;  // residual / eta_r_se (kNone: / sigma)
  std::string warning;  // e.g. sigma* outside the points' stresses
};

struct WyartCatesOutcome {
  bool ok = false;
  WyartCatesFit fit;
  FitProblem problem;  // component: 0 phi, 1 sigma, 2 eta_r, 3 eta_r_se
};

double wyart_cates_fraction(double sigma, double sigma_star, double beta);  // f(sigma)
double wyart_cates_phi_j(double sigma, const WyartCatesParams& p);
double wyart_cates_eta(double phi, double sigma, const WyartCatesParams& p);  // +inf at jamming

// Refuses a bad point (naming it and its component), a mix of points with and without errors
// under kAuto, fewer than 5 points, fewer than 2 distinct phi or fewer than 4 distinct sigma.
WyartCatesOutcome fit_wyart_cates(const std::vector<FlowPoint>& points,
                                  FitWeights weights = FitWeights::kAuto);

}  // namespace lfdem::analysis
