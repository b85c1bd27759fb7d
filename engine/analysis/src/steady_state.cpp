// The blocking estimator and the drift flag of steady_state.hpp.
#include "lfdem/analysis/steady_state.hpp"

#include <algorithm>
#include <cmath>

namespace lfdem::analysis {
namespace {

struct Level {
  std::vector<double> blocks;  // block means, oldest first
  double variance = 0;         // plain (1/n) variance of the blocks
  double lag1 = 0;             // plain (1/n) lag-1 autocovariance of the blocks
};

Level describe(std::vector<double> blocks) {
  Level l;
  const double n = static_cast<double>(blocks.size());
  double mean = 0;
  for (double b : blocks) mean += b;
  mean /= n;
  for (std::size_t i = 0; i < blocks.size(); ++i) {
    const double d = blocks[i] - mean;
    l.variance += d * d;
    if (i + 1 < blocks.size()) l.lag1 += d * (blocks[i + 1] - mean);
  }
  l.variance /= n;
  l.lag1 /= n;
  l.blocks = std::move(blocks);
  return l;
}

// Variance of the grand mean estimated from one level's blocks.
double mean_variance(const Level& l) {
  return l.variance / static_cast<double>(l.blocks.size() - 1);
}

// Level 0 is the data; each next level averages pairs, dropping the oldest value when odd.
std::vector<Level> blocking_levels(const std::vector<double>& values) {
  std::vector<Level> levels;
  std::vector<double> cur = values;
  while (cur.size() >= kMinBlocks) {
    std::vector<double> next;
    const std::size_t skip = cur.size() % 2;
    next.reserve(cur.size() / 2);
    for (std::size_t i = skip; i + 1 < cur.size(); i += 2) next.push_back(0.5 * (cur[i] + cur[i + 1]));
    levels.push_back(describe(std::move(cur)));
    cur = std::move(next);
  }
  return levels;
}

// Mean and standard error of a set of (independent) block means.
void mean_and_error(const double* b, std::size_t n, double& mean, double& se) {
  mean = 0;
  for (std::size_t i = 0; i < n; ++i) mean += b[i];
  mean /= static_cast<double>(n);
  double ss = 0;
  for (std::size_t i = 0; i < n; ++i) ss += (b[i] - mean) * (b[i] - mean);
  se = n > 1 ? std::sqrt(ss / static_cast<double>(n - 1) / static_cast<double>(n))
             : SteadyEstimate::kNaN;
}

// The variance of a mean of n values whose lag-1 correlation is r is, for AR(1)-like values,
// (1 + r) / (1 - r) times the uncorrelated s^2 / n.
double correlation_factor(double r) { return std::sqrt((1 + r) / (1 - r)); }

// |slope| / SE(slope) of an ordinary least-squares line through the block means.
double trend_sigmas(const std::vector<double>& b) {
  const std::size_t n = b.size();
  if (n < 3) return SteadyEstimate::kNaN;
  double tm = 0.5 * static_cast<double>(n - 1), ym = 0;
  for (double y : b) ym += y;
  ym /= static_cast<double>(n);
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double dt = static_cast<double>(i) - tm;
    sxx += dt * dt;
    sxy += dt * (b[i] - ym);
  }
  const double slope = sxy / sxx;
  double rss = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = b[i] - ym - slope * (static_cast<double>(i) - tm);
    rss += r * r;
  }
  const double se = std::sqrt(rss / static_cast<double>(n - 2) / sxx);
  if (se == 0) return slope == 0 ? 0 : std::numeric_limits<double>::infinity();
  return std::fabs(slope) / se;
}

}  // namespace

double SteadyEstimate::relative_error() const {
  if (!has_error() || mean == 0) return kNaN;
  return std_error / std::fabs(mean);
}

double chi2_quantile_95(double dof) {
  // Tabulated for the small degrees of freedom the plateau test meets most; Wilson-Hilferty
  // beyond, where it is accurate to better than 0.1 %.
  static const double kTable[] = {3.841, 5.991, 7.815, 9.488, 11.070, 12.592, 14.067, 15.507,
                                  16.919, 18.307, 19.675, 21.026, 22.362, 23.685, 24.996,
                                  26.296, 27.587, 28.869, 30.144, 31.410};
  const double k = std::round(dof);
  if (k >= 1 && k <= 20 && std::fabs(dof - k) < 1e-9) return kTable[static_cast<int>(k) - 1];
  const double z = 1.6448536269514722;  // standard normal 95 % quantile
  const double c = 2.0 / (9.0 * dof);
  const double t = 1.0 - c + z * std::sqrt(c);
  return dof * t * t * t;
}

SteadyEstimate estimate(const std::vector<double>& values) {
  SteadyEstimate e;
  e.samples = values.size();
  if (values.empty()) return e;
  double sum = 0;
  for (double v : values) sum += v;
  e.mean = sum / static_cast<double>(values.size());

  const std::vector<Level> levels = blocking_levels(values);
  if (levels.empty()) return e;  // too short for any error estimate

  // Jonsson's statistic: M_j = sum over levels k >= j of n_k (lag1_k / variance_k)^2, which is
  // chi-squared with (levels - j) degrees of freedom when the blocks of those levels are
  // uncorrelated.
  const std::size_t d = levels.size();
  std::vector<double> m(d + 1, 0.0);
  for (std::size_t k = d; k-- > 0;) {
    const Level& l = levels[k];
    const double r = l.variance > 0 ? l.lag1 / l.variance : 0;
    m[k] = m[k + 1] + static_cast<double>(l.blocks.size()) * r * r;
  }
  std::size_t chosen = d - 1;
  for (std::size_t j = 0; j < d; ++j) {
    if (m[j] < chi2_quantile_95(static_cast<double>(d - j))) {
      chosen = j;
      break;
    }
  }
  // Passing only at the coarsest level (one degree of freedom, a handful of blocks) is no
  // evidence of a plateau: the error is then reported but flagged as a lower bound.
  e.plateau = chosen + 1 < d;
  // The first passing level still carries some of the correlation (its estimate is biased low
  // by about the correlation time over the block size); take the next level when it is larger
  // and still has enough blocks to be a stable estimate.
  if (e.plateau && levels[chosen + 1].blocks.size() >= 2 * kMinBlocks &&
      mean_variance(levels[chosen + 1]) > mean_variance(levels[chosen]))
    chosen += 1;
  const Level& l = levels[chosen];
  const std::size_t nb = l.blocks.size();
  e.block_size = values.size() / nb;
  e.blocks = nb;
  // What correlation is left between the chosen blocks (much of it when the window is only a
  // few correlation times long) widens the error instead of being ignored.
  const double r = l.variance > 0 ? l.lag1 / l.variance : 0;
  e.block_correlation = std::min(std::max(r, 0.0), kMaxBlockLag1);
  e.std_error = std::sqrt(mean_variance(l)) * correlation_factor(e.block_correlation);

  // Drift: the two halves of the chosen level's blocks, and a trend through all of them. Their
  // errors are NOT widened by the blocks' correlation: a relaxation (a step, a trend, a decay)
  // is itself a correlation of the blocks, and widening by it hides the drift; a few false
  // alarms in windows shorter than about 50 correlation times are the price (tests/analysis).
  const std::size_t half = nb / 2;
  double m1, s1, m2, s2;
  mean_and_error(l.blocks.data(), half, m1, s1);
  mean_and_error(l.blocks.data() + (nb - half), half, m2, s2);
  const double combined = std::sqrt(s1 * s1 + s2 * s2);
  e.halves_sigmas = combined > 0 ? std::fabs(m2 - m1) / combined
                                 : (m1 == m2 ? 0 : std::numeric_limits<double>::infinity());
  e.trend_sigmas = trend_sigmas(l.blocks);
  e.drift = e.halves_sigmas > kDriftSigmas || e.trend_sigmas > kDriftSigmas;
  return e;
}

SteadyEstimate steady_estimate(const std::vector<double>& strain,
                               const std::vector<double>& values, double discard_strain) {
  std::vector<double> window;
  const std::size_t n = std::min(strain.size(), values.size());
  window.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    if (strain[i] >= discard_strain - 1e-12) window.push_back(values[i]);
  return estimate(window);
}

}  // namespace lfdem::analysis
