// The /result quantities and the JSON of their steady-state estimates.
#include "lfdem/server/result_quantities.hpp"

#include <cmath>

#include "lfdem/server/json_number.hpp"

namespace lfdem::server {

using nlohmann::json;

const std::vector<ResultQuantity>& result_quantities() {
  static const std::vector<ResultQuantity> kList = {
      {"eta_r", &Sample::eta_r},
      {"N1", &Sample::N1},
      {"N2", &Sample::N2},
      {"pressure", &Sample::pressure},
      {"contacts_per_particle", &Sample::contacts_per_particle},
      {"frictional_contacts_per_particle", &Sample::frictional_contacts_per_particle},
      {"shear_rate", &Sample::shear_rate},
      {"shear_stress", &Sample::shear_stress},
  };
  return kList;
}

const std::vector<std::string>& estimate_fields() {
  static const std::vector<std::string> kFields = {"mean",   "std_error", "samples", "block_size",
                                                   "blocks", "plateau",   "drift"};
  return kFields;
}

json estimate_json(const analysis::SteadyEstimate& e) {
  const auto number = finite_or_null;
  const bool has_error = e.has_error();
  json j = json::object();
  j["mean"] = e.valid() ? number(e.mean) : json();
  j["std_error"] = has_error ? number(e.std_error) : json();
  j["samples"] = e.samples;
  j["block_size"] = has_error ? json(e.block_size) : json();
  j["blocks"] = has_error ? json(e.blocks) : json();
  j["plateau"] = e.plateau;
  j["drift"] = has_error ? json(e.drift) : json();
  return j;
}

json quantity_estimates(const std::vector<Sample>& rows, double discard_strain,
                        std::size_t* samples) {
  std::vector<double> strain;
  strain.reserve(rows.size());
  for (const Sample& s : rows) strain.push_back(s.strain);
  json out = json::object();
  std::size_t n = 0;
  for (const ResultQuantity& q : result_quantities()) {
    std::vector<double> v;
    v.reserve(rows.size());
    for (const Sample& s : rows) v.push_back(s.*(q.member));
    const analysis::SteadyEstimate e = analysis::steady_estimate(strain, v, discard_strain);
    n = e.samples;
    out[q.name] = estimate_json(e);
  }
  if (samples) *samples = n;
  return out;
}

const char* steady_method_name() { return "blocking"; }

const char* steady_method_detail() {
  return "mean over rows with strain >= discard_strain; standard error by Flyvbjerg-Petersen "
         "blocking with the block size chosen automatically (Jonsson's plateau test, at least 8 "
         "blocks; plateau=false: no plateau found, the error is a lower bound); drift: the "
         "window's halves differ by more than 3 combined standard errors or the block means "
         "have a linear trend beyond 3 of its standard errors";
}

}  // namespace lfdem::server
