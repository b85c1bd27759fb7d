// Steady-state statistics of one time series: the mean over a window, its standard error with
// an automatic block size, and a drift flag. This is the one estimator of the project: the
// daemon's /result, the sweep table, the `until` stopping rule and the validation commands all
// call it. Pure functions on plain vectors; thread-safe.
//
// Standard error. Neighbouring output rows are correlated, so the naive sd/sqrt(n) is too small.
// The series is blocked as Flyvbjerg and Petersen do (J. Chem. Phys. 91, 461 (1989)): level 0 is
// the data, level k+1 averages neighbouring pairs of level k (the oldest row of an odd level is
// dropped, it is the one nearest the transient). At each level the variance of the mean is
// s_k^2 / n_k (s_k^2 the plain variance of the n_k blocks); it grows with k until the blocks are
// longer than the correlation time, then plateaus. The plateau level is chosen automatically
// with Jonsson's test (Phys. Rev. E 98, 043304 (2018)): the first level j from which the blocks'
// lag-1 autocorrelation is, over all coarser levels together, consistent with zero (a chi-squared
// test at 95 %); when the next level's estimate is larger and it still has 2 kMinBlocks blocks,
// that level is used instead, which removes most of the low bias left at the first passing
// level. Levels with fewer than kMinBlocks blocks are not used; when no usable level
// passes, the coarsest usable one is taken and `plateau` is false (the error is then a lower
// bound, and `until` does not trust it). Whatever lag-1 correlation r the chosen blocks still
// have (clamped to [0, kMaxBlockLag1]) widens the error by sqrt((1 + r) / (1 - r)), the
// variance factor of a mean of AR(1) values. In windows 10-50 correlation times long the plain
// blocking error is 20-50 % low and 2 SE cover 77-88 % instead of 95 %; widened, the error is
// within about 15 % on average and covers 87-94 %; in long windows it is unbiased (+1-3 %)
// instead of up to 8 % low. The price is a noisier error: from one realisation to the next it
// scatters by 15-25 % of the exact value rather than 10-20 % (measured on AR(1), rho <= 0.95).
//
// Drift. The window's two halves (the blocks of the chosen level, split in time) differ by more
// than kDriftSigmas combined standard errors, or the block means have a linear trend in time
// whose slope exceeds kDriftSigmas of its own standard error. These two errors are not widened
// by the blocks' correlation (a relaxation would widen them and hide itself).
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

namespace lfdem::analysis {

constexpr std::size_t kMinBlocks = 8;   // fewest blocks a blocking level may have
constexpr double kDriftSigmas = 3.0;    // drift threshold, in standard errors
constexpr double kMaxBlockLag1 = 0.9;   // cap of the blocks' lag-1 correlation in the widening

struct SteadyEstimate {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  std::size_t samples = 0;     // values in the window
  double mean = kNaN;          // plain mean of every value in the window
  double std_error = kNaN;     // blocking standard error of the mean; NaN with < kMinBlocks values
  std::size_t block_size = 0;  // values per block at the chosen level (1 = no blocking)
  std::size_t blocks = 0;      // blocks at the chosen level
  bool plateau = false;        // the chosen level passed the plateau test
  bool drift = false;          // halves differ or a significant trend (see above)
  double halves_sigmas = kNaN; // |mean(second half) - mean(first half)| / combined error
  double trend_sigmas = kNaN;  // |slope| / its standard error, on the block means
  double block_correlation = 0;  // lag-1 correlation of the chosen blocks used to widen the error

  bool valid() const { return samples > 0; }
  bool has_error() const { return std_error == std_error; }  // not NaN
  // std_error / |mean|; NaN without an error or with a zero mean.
  double relative_error() const;
};

// Estimates the whole series (values in time order).
SteadyEstimate estimate(const std::vector<double>& values);

// Estimates values[i] for strain[i] >= discard_strain (the steady window); both vectors are in
// time order; extra entries of the longer one are ignored.
SteadyEstimate steady_estimate(const std::vector<double>& strain,
                               const std::vector<double>& values, double discard_strain);

// Upper 95 % quantile of the chi-squared distribution with `dof` degrees of freedom
// (Wilson-Hilferty; within 1 % of the exact value for dof >= 1 at this level).
double chi2_quantile_95(double dof);

}  // namespace lfdem::analysis
