// Weighted nonlinear least squares for the fits of this library (jamming_fit.cpp,
// wyart_cates.cpp): Levenberg-Marquardt on chi2 = sum_i ((y_i - m_i(p)) / s_i)^2 with a
// forward-difference Jacobian, and the Gauss-Newton covariance (J^T W J)^-1 at the minimum.
// Private to engine/analysis/src. Pure functions; thread-safe.
#pragma once

#include <functional>
#include <vector>

namespace lfdem::analysis::detail {

// The model's value at every point for parameters p; a value that is not finite (the law
// beyond its divergence) makes the step that produced it rejected.
using Model = std::function<std::vector<double>(const std::vector<double>& p)>;

struct LsqResult {
  std::vector<double> p;                 // parameters at the minimum
  double chi2 = 0;                       // weighted sum of squares there
  std::vector<std::vector<double>> cov;  // (J^T W J)^-1; empty when singular
  bool converged = false;
};

// y the data, s their standard errors (all > 0; pass 1s for an unweighted fit), p0 a start
// where the model is finite. `step` is the finite-difference step of each parameter.
LsqResult levenberg_marquardt(const Model& model, const std::vector<double>& y,
                              const std::vector<double>& s, std::vector<double> p0,
                              const std::vector<double>& step, int max_iterations = 200);

// chi2 of the model at p (+inf where the model is not finite).
double weighted_chi2(const Model& model, const std::vector<double>& y,
                     const std::vector<double>& s, const std::vector<double>& p);

// Inverse of a small symmetric positive-definite matrix (Gauss-Jordan with pivoting); empty
// when singular.
std::vector<std::vector<double>> invert(std::vector<std::vector<double>> a);

}  // namespace lfdem::analysis::detail
