// The strain relaxation of the seed paper's Fig. 8: y(gamma) = A exp(-B gamma) + C, fitted by
// nonlinear least squares to (strain, value) points. Pure functions; thread-safe. gamma is the
// strain (dimensionless), A and C have the units of the column fitted, B is per unit strain.
//
// Method (variable projection). For a fixed B the model is linear in A and C, so the
// residual sum of squares RSS(B) is that of a two-parameter linear fit. RSS(B) is scanned on a
// logarithmic grid of B between 1e-3 and 1e3 over the strain span, and the best cell refined by
// golden-section search. B at an end of the grid means no relaxation is resolved in the window
// and is reported as such (bounded = false).
//
// Errors. The usual asymptotic ones: cov = s^2 (J^T J)^-1 with J the Jacobian of the model in
// (A, B, C) at the optimum and s^2 = RSS / (n - 3).
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "lfdem/analysis/jamming_fit.hpp"  // FitProblem

namespace lfdem::analysis {

struct RelaxationFit {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double A = kNaN, B = kNaN, C = kNaN;
  double se_A = kNaN, se_B = kNaN, se_C = kNaN;
  double rss = kNaN;
  std::size_t points = 0;
  bool bounded = true;  // false when B sits at an end of the scanned range
};

struct RelaxationFitOutcome {
  bool ok = false;
  RelaxationFit fit;   // when ok
  FitProblem problem;  // when !ok (component 0: strain, 1: value)
};

double relaxation_law(double strain, double A, double B, double C);

// Refuses fewer than 4 points (the fit has three parameters and needs a residual degree of
// freedom), non-finite values, and a window with fewer than 3 distinct strains.
RelaxationFitOutcome fit_relaxation(const std::vector<double>& strain, const std::vector<double>& value);

}  // namespace lfdem::analysis
