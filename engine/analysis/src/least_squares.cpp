// Levenberg-Marquardt with a numerical Jacobian (least_squares.hpp).
#include "least_squares.hpp"

#include <cmath>
#include <limits>

namespace lfdem::analysis::detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool all_finite(const std::vector<double>& v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

// Solves a x = b by Gaussian elimination with partial pivoting; false when singular.
bool solve(std::vector<std::vector<double>> a, std::vector<double> b, std::vector<double>& x) {
  const std::size_t n = b.size();
  for (std::size_t c = 0; c < n; ++c) {
    std::size_t piv = c;
    for (std::size_t r = c + 1; r < n; ++r)
      if (std::fabs(a[r][c]) > std::fabs(a[piv][c])) piv = r;
    if (!(std::fabs(a[piv][c]) > 0)) return false;
    std::swap(a[c], a[piv]);
    std::swap(b[c], b[piv]);
    for (std::size_t r = c + 1; r < n; ++r) {
      const double f = a[r][c] / a[c][c];
      for (std::size_t k = c; k < n; ++k) a[r][k] -= f * a[c][k];
      b[r] -= f * b[c];
    }
  }
  x.assign(n, 0);
  for (std::size_t r = n; r-- > 0;) {
    double s = b[r];
    for (std::size_t k = r + 1; k < n; ++k) s -= a[r][k] * x[k];
    x[r] = s / a[r][r];
  }
  return all_finite(x);
}

}  // namespace

double weighted_chi2(const Model& model, const std::vector<double>& y,
                     const std::vector<double>& s, const std::vector<double>& p) {
  const std::vector<double> m = model(p);
  double c = 0;
  for (std::size_t i = 0; i < y.size(); ++i) {
    if (!std::isfinite(m[i])) return kInf;
    const double r = (y[i] - m[i]) / s[i];
    c += r * r;
  }
  return c;
}

std::vector<std::vector<double>> invert(std::vector<std::vector<double>> a) {
  const std::size_t n = a.size();
  std::vector<std::vector<double>> inv(n, std::vector<double>(n, 0));
  for (std::size_t i = 0; i < n; ++i) inv[i][i] = 1;
  for (std::size_t c = 0; c < n; ++c) {
    std::size_t piv = c;
    for (std::size_t r = c + 1; r < n; ++r)
      if (std::fabs(a[r][c]) > std::fabs(a[piv][c])) piv = r;
    if (!(std::fabs(a[piv][c]) > 1e-300)) return {};
    std::swap(a[c], a[piv]);
    std::swap(inv[c], inv[piv]);
    const double d = a[c][c];
    for (std::size_t k = 0; k < n; ++k) a[c][k] /= d, inv[c][k] /= d;
    for (std::size_t r = 0; r < n; ++r) {
      if (r == c) continue;
      const double f = a[r][c];
      for (std::size_t k = 0; k < n; ++k) a[r][k] -= f * a[c][k], inv[r][k] -= f * inv[c][k];
    }
  }
  for (const auto& row : inv)
    if (!all_finite(row)) return {};
  return inv;
}

LsqResult levenberg_marquardt(const Model& model, const std::vector<double>& y,
                              const std::vector<double>& s, std::vector<double> p,
                              const std::vector<double>& step, int max_iterations) {
  const std::size_t n = y.size(), k = p.size();
  LsqResult out;
  double chi2 = weighted_chi2(model, y, s, p);
  std::vector<std::vector<double>> jtj(k, std::vector<double>(k));
  std::vector<double> jtr(k);
  auto build = [&](const std::vector<double>& at) {
    const std::vector<double> m0 = model(at);
    std::vector<std::vector<double>> jac(k, std::vector<double>(n));
    for (std::size_t j = 0; j < k; ++j) {
      std::vector<double> q = at;
      double h = step[j];
      q[j] += h;
      std::vector<double> m1 = model(q);
      if (!all_finite(m1)) {  // step the other way where the law diverges
        h = -h;
        q[j] = at[j] + h;
        m1 = model(q);
      }
      for (std::size_t i = 0; i < n; ++i) jac[j][i] = (m1[i] - m0[i]) / h / s[i];
    }
    for (std::size_t a = 0; a < k; ++a) {
      jtr[a] = 0;
      for (std::size_t i = 0; i < n; ++i) jtr[a] += jac[a][i] * (y[i] - m0[i]) / s[i];
      for (std::size_t b = 0; b < k; ++b) {
        jtj[a][b] = 0;
        for (std::size_t i = 0; i < n; ++i) jtj[a][b] += jac[a][i] * jac[b][i];
      }
    }
  };
  double lambda = 1e-3;
  build(p);
  for (int it = 0; it < max_iterations && std::isfinite(chi2); ++it) {
    bool improved = false;
    for (int tries = 0; tries < 40 && !improved; ++tries) {
      std::vector<std::vector<double>> a = jtj;
      for (std::size_t d = 0; d < k; ++d) a[d][d] += lambda * (jtj[d][d] > 0 ? jtj[d][d] : 1);
      std::vector<double> dp;
      if (!solve(a, jtr, dp)) {
        lambda *= 10;
        continue;
      }
      std::vector<double> q = p;
      for (std::size_t d = 0; d < k; ++d) q[d] += dp[d];
      const double c = weighted_chi2(model, y, s, q);
      if (c < chi2) {
        const double gain = chi2 - c;
        p = q;
        chi2 = c;
        lambda = std::max(lambda / 10, 1e-12);
        improved = true;
        if (gain <= 1e-12 * (1 + chi2)) out.converged = true;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) {  // no step lowers chi2: a minimum to the precision of the steps
      out.converged = true;
      break;
    }
    build(p);
    if (out.converged) break;
  }
  build(p);
  out.p = p;
  out.chi2 = chi2;
  out.cov = invert(jtj);
  return out;
}

}  // namespace lfdem::analysis::detail
