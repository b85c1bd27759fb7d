// A sweep table read for fitting, the one reading shared by the daemon (the sweep forms of
// POST /v1/analysis/jamming-fit and /wyart-cates) and lfdem fit-jamming / fit-wyart-cates (the
// CSV that `lfdemctl sweep table --csv` writes): which rows count, which columns give phi,
// sigma, eta_r and their errors, how replicas are pooled and how a stress or rate window
// groups points per phi. Pure functions; thread-safe. Units: sigma in sigma0, rate in
// gamma0_dot (the table's), phi a volume fraction, eta_r dimensionless.
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "lfdem/analysis/jamming_fit.hpp"
#include "lfdem/analysis/wyart_cates.hpp"

namespace lfdem::analysis {

// The columns read, by name. phi is the sweep's configuration.generate.phi (an axis or the
// base's, which a table lacking the axis cannot show: then the table cannot be fitted).
struct FlowTableColumns {
  static constexpr const char* kPhi = "configuration.generate.phi";
  static constexpr const char* kEta = "eta_r_mean";
  static constexpr const char* kEtaSe = "eta_r_std_error";
  static constexpr const char* kStress = "shear_stress_mean";
  static constexpr const char* kStressSe = "shear_stress_std_error";
  static constexpr const char* kRate = "shear_rate_mean";
  static constexpr const char* kContacts = "contacts_per_particle_mean";
  static constexpr const char* kFrictional = "frictional_contacts_per_particle_mean";
  static constexpr const char* kReplicas = "replicas";  // set on aggregated rows only
  static constexpr const char* kState = "state";
};

// One point of a sweep as the fits see it (NaN where the table has no number).
struct TablePoint {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  std::size_t row = 0;  // index into the table's rows
  double phi = kNaN, sigma = kNaN, sigma_se = kNaN, rate = kNaN;
  double eta_r = kNaN, eta_r_se = kNaN;
  double frictional_fraction = kNaN;  // frictional contacts / contacts: the measured f
  int replicas = 1;
};

struct FlowTableRead {
  bool ok = false;
  std::string error;  // names the missing column when !ok
  std::vector<TablePoint> points;
};

// Cells as text: a number as written (%.17g), an empty cell for null. Rows used: the
// aggregated ones (a number in `replicas`) when the table has any, else every row in state
// completed (or every row, without a state column); rows without phi or eta_r are skipped.
FlowTableRead read_flow_table(const std::vector<std::string>& columns,
                              const std::vector<std::vector<std::string>>& rows);

// Replicas of one point pooled: the mean of their means, and the larger of the propagated
// error sqrt(sum se^2)/n and the between-replica error sd/sqrt(n) (n >= 2). NaN errors among
// the replicas make the propagated part NaN (then the between-replica part alone, if n >= 2).
struct PooledEstimate {
  double mean = std::numeric_limits<double>::quiet_NaN();
  double std_error = std::numeric_limits<double>::quiet_NaN();
  int count = 0;
};
PooledEstimate pool_replicas(const std::vector<double>& means, const std::vector<double>& ses);

// A window on the measured stress (kStress) or rate (kRate), inclusive, each bound widened by
// a relative 1e-9: an imposed stress of 0.1 is measured 0.0999999999999998, and a window
// [0.1, 0.3] must hold it.
struct FlowWindow {
  enum class By { kStress, kRate } by = By::kStress;
  double lo = 0, hi = std::numeric_limits<double>::infinity();
};
const char* flow_window_name(FlowWindow::By by);  // "stress" | "rate"

// Per phi (ascending), the points in the window: eta_r their mean, eta_r_se the error of that
// mean sqrt(sum se^2)/n (NaN if any lacks one). `members[i]` lists the points' rows.
struct PhiGroups {
  std::vector<JammingPoint> points;
  std::vector<std::vector<std::size_t>> members;
};
PhiGroups group_by_phi(const std::vector<TablePoint>& points, const FlowWindow& window);

// The groups the jamming law can take (eta_r finite and above eta_floor, jamming_eta_floor of
// the fit's options: 1 by default, as the law gives eta_r > A for any phi > 0) and the indices
// into `all` of the rest. A small box under imposed stress that jams on and off can average to
// eta_r <= 1; that is a run's result, left out of a fit, not an error of the caller's.
struct FittableGroups {
  PhiGroups kept;
  std::vector<std::size_t> left_out;
};
FittableGroups fittable_groups(const PhiGroups& all, double eta_floor);

// The points as Wyart-Cates points (sigma the measured stress), input order.
std::vector<FlowPoint> flow_points(const std::vector<TablePoint>& points);

}  // namespace lfdem::analysis
