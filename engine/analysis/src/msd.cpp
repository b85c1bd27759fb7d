// MSD slope over the steady window from its increments (msd.hpp).
#include "lfdem/analysis/msd.hpp"

#include <algorithm>

namespace lfdem::analysis {

MsdSlope msd_slope(const std::vector<double>& strain, const std::vector<double>& msd,
                   double from_strain) {
  MsdSlope out;
  const std::size_t n = std::min(strain.size(), msd.size());
  std::size_t first = 0;
  while (first < n && strain[first] < from_strain - 1e-12) ++first;
  if (first >= n) return out;
  out.from_strain = strain[first];
  out.to_strain = strain[n - 1];
  std::vector<double> inc;
  inc.reserve(n - first);
  for (std::size_t i = first; i + 1 < n; ++i) {
    const double ds = strain[i + 1] - strain[i];
    if (ds > 0) inc.push_back((msd[i + 1] - msd[i]) / ds);
  }
  out.increments = estimate(inc);
  if (out.increments.valid()) out.slope = out.increments.mean;
  out.std_error = out.increments.std_error;
  return out;
}

}  // namespace lfdem::analysis
