// The steady-state quantities of GET /v1/jobs/{id}/result, written once: /result, the sweep
// table (its q_mean, q_std_error, q_drift columns) and anything else that reports per-quantity
// estimates iterate result_quantities(). Each estimate is the one of lfdem_analysis
// (lfdem/analysis/steady_state.hpp); estimate_json() is its JSON shape. Pure functions over
// constant tables; thread-safe. Units are those of the time-series columns (sample_columns()).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lfdem/analysis/steady_state.hpp"
#include "lfdem/sample.hpp"

namespace lfdem::server {

struct ResultQuantity {
  const char* name;         // the time-series column, also the key under "quantities"
  double Sample::*member;   // where a row holds it
};

// eta_r, N1, N2, pressure, contacts_per_particle, frictional_contacts_per_particle, shear_rate,
// shear_stress, in this order.
const std::vector<ResultQuantity>& result_quantities();

// The keys of one quantity's estimate, in order: mean, std_error, samples, block_size, blocks,
// plateau, drift.
const std::vector<std::string>& estimate_fields();

// {"mean", "std_error", "samples", "block_size", "blocks", "plateau", "drift"}: mean null
// without samples; std_error, block_size, blocks and drift null when the window is too short
// for an error estimate (fewer than analysis::kMinBlocks rows); plateau false then.
nlohmann::json estimate_json(const analysis::SteadyEstimate& e);

// The estimates of every result quantity over rows with strain >= discard_strain, keyed by
// name, in result_quantities() order; `samples` receives the window's row count.
nlohmann::json quantity_estimates(const std::vector<Sample>& rows, double discard_strain,
                                  std::size_t* samples = nullptr);

// /result's "method" and "method_detail".
const char* steady_method_name();
const char* steady_method_detail();

}  // namespace lfdem::server
