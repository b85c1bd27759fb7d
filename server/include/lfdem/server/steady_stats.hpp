// Steady-state statistics of a time series: the mean over the rows at strain >= a discard
// strain, and its standard error by non-overlapping batch means, so that the correlation
// between neighbouring output rows does not shrink the error bar. Pure functions, thread-safe.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace lfdem::server {

struct SteadyEstimate {
  std::size_t samples = 0;  // rows in the window
  std::size_t batches = 0;  // batches the standard error was computed from
  double mean = 0;          // plain mean of every row in the window
  double std_error = 0;     // batch-means standard error of the mean; 0 when batches < 2
  bool valid() const { return samples > 0; }
};

// The rows are used in order. With n rows and B = min(kMaxBatches, n / kMinBatchSize) batches
// (at least 1) of m = n / B rows each, the mean is that of all n rows; for the error the
// first n - B*m rows (the ones nearest the transient) are left out, the batch means b_k are
// formed and SE = sd(b_k) / sqrt(B). When there are too
// few rows for kMinBatchSize-row batches, each row is its own batch (B = n): a naive error that
// underestimates correlated noise, which the batches field makes visible.
constexpr std::size_t kMaxBatches = 10;
constexpr std::size_t kMinBatchSize = 5;

SteadyEstimate batch_means(const std::vector<double>& values);

// Selects values[i] for strain[i] >= discard_strain and estimates them.
SteadyEstimate steady_estimate(const std::vector<double>& strain,
                               const std::vector<double>& values, double discard_strain);

inline const char* steady_method_name() { return "batch_means"; }

}  // namespace lfdem::server
