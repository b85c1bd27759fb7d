// The slope of a mean-square displacement against strain over the steady window, with an
// honest error. Pure function; thread-safe. MSD in a_s^2, strain dimensionless, slope in a_s^2
// per unit strain (twice the shear-induced self-diffusivity in that direction, in a_s^2 per
// unit strain; a zero slope in y is the paper's sign of layering).
//
// Method. The MSD at successive output rows is strongly correlated (each value contains all
// the earlier displacement), so a least-squares fit of MSD against strain with independent
// residuals would give far too small an error. The increments are not: the slope is taken as
// the mean of the increments (MSD[i+1] - MSD[i]) / (strain[i+1] - strain[i]) over consecutive
// rows inside the window, and its standard error is the project's steady-state estimator's
// (steady_state.hpp: automatic blocking), which absorbs the increments' short-range
// correlation. With rows equally spaced in strain (output.every_strain) this mean equals
// (MSD(end) - MSD(start)) / (end - start). The estimator's drift flag on the increments
// says the slope itself changes over the window (the MSD curves: not yet diffusive, or
// caging setting in).
#pragma once

#include <cstddef>
#include <vector>

#include "lfdem/analysis/steady_state.hpp"

namespace lfdem::analysis {

struct MsdSlope {
  double slope = SteadyEstimate::kNaN;       // a_s^2 per unit strain; NaN with < 2 rows
  double std_error = SteadyEstimate::kNaN;   // NaN when the increments are too few (< kMinBlocks)
  double from_strain = SteadyEstimate::kNaN; // first row of the window used
  double to_strain = SteadyEstimate::kNaN;   // last row of the window used
  SteadyEstimate increments;                 // the estimator's view of the increments

  bool valid() const { return slope == slope; }
};

// Rows with strain >= from_strain (both vectors in time order; extra entries of the longer one
// ignored); pairs of rows with no strain between them are skipped.
MsdSlope msd_slope(const std::vector<double>& strain, const std::vector<double>& msd,
                   double from_strain);

}  // namespace lfdem::analysis
