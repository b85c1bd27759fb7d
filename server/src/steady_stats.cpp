// Batch-means estimates of steady-state averages.
#include "lfdem/server/steady_stats.hpp"

#include <algorithm>
#include <cmath>

namespace lfdem::server {

SteadyEstimate batch_means(const std::vector<double>& values) {
  SteadyEstimate e;
  const std::size_t n = values.size();
  e.samples = n;
  if (n == 0) return e;
  std::size_t batches = std::min(kMaxBatches, n / kMinBatchSize);
  if (batches < 2) batches = n;  // too short for real batches: one row per batch
  const std::size_t m = n / batches;
  const std::size_t skip = n - batches * m;
  e.batches = batches;

  std::vector<double> means(batches, 0.0);
  for (std::size_t b = 0; b < batches; ++b) {
    double s = 0;
    for (std::size_t k = 0; k < m; ++k) s += values[skip + b * m + k];
    means[b] = s / static_cast<double>(m);
  }
  double all = 0;
  for (double v : values) all += v;
  e.mean = all / static_cast<double>(n);
  if (batches >= 2) {
    double total = 0;
    for (double v : means) total += v;
    const double grand = total / static_cast<double>(batches);
    double ss = 0;
    for (double v : means) ss += (v - grand) * (v - grand);
    const double var = ss / static_cast<double>(batches - 1);
    e.std_error = std::sqrt(var / static_cast<double>(batches));
  }
  return e;
}

SteadyEstimate steady_estimate(const std::vector<double>& strain,
                               const std::vector<double>& values, double discard_strain) {
  std::vector<double> window;
  const std::size_t n = std::min(strain.size(), values.size());
  window.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    if (strain[i] >= discard_strain - 1e-12) window.push_back(values[i]);
  return batch_means(window);
}

}  // namespace lfdem::server
