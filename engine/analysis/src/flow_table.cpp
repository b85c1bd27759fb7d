// Reading a sweep table for the fits (flow_table.hpp).
#include "lfdem/analysis/flow_table.hpp"

#include <cmath>
#include <cstdlib>
#include <map>

namespace lfdem::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double number(const std::string& cell) {
  if (cell.empty()) return kNaN;
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  return end && *end == '\0' ? v : kNaN;
}

}  // namespace

FlowTableRead read_flow_table(const std::vector<std::string>& columns,
                              const std::vector<std::vector<std::string>>& rows) {
  using C = FlowTableColumns;
  FlowTableRead out;
  auto find = [&](const char* name) -> long {
    for (std::size_t i = 0; i < columns.size(); ++i)
      if (columns[i] == name) return static_cast<long>(i);
    return -1;
  };
  const long phi = find(C::kPhi), eta = find(C::kEta);
  for (const auto& [idx, name] : {std::pair{phi, C::kPhi}, std::pair{eta, C::kEta}})
    if (idx < 0) {
      out.error = std::string("the table has no column ") + name +
                  (name == C::kPhi ? " (the sweep needs configuration.generate.phi as an axis)"
                                   : "");
      return out;
    }
  const long eta_se = find(C::kEtaSe), stress = find(C::kStress), stress_se = find(C::kStressSe),
             rate = find(C::kRate), contacts = find(C::kContacts),
             frictional = find(C::kFrictional), replicas = find(C::kReplicas),
             state = find(C::kState);
  auto cell = [&](const std::vector<std::string>& r, long i) {
    return i >= 0 && static_cast<std::size_t>(i) < r.size() ? number(r[i]) : kNaN;
  };
  bool aggregated = false;
  for (const auto& r : rows) aggregated = aggregated || std::isfinite(cell(r, replicas));
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const auto& r = rows[k];
    if (aggregated) {
      if (!std::isfinite(cell(r, replicas))) continue;
    } else if (state >= 0 &&
               (static_cast<std::size_t>(state) >= r.size() || r[state] != "completed")) {
      continue;
    }
    TablePoint p;
    p.row = k;
    p.phi = cell(r, phi);
    p.eta_r = cell(r, eta);
    if (!std::isfinite(p.phi) || !std::isfinite(p.eta_r)) continue;
    p.eta_r_se = cell(r, eta_se);
    p.sigma = cell(r, stress);
    p.sigma_se = cell(r, stress_se);
    p.rate = cell(r, rate);
    const double c = cell(r, contacts), f = cell(r, frictional);
    p.frictional_fraction = c > 0 ? f / c : kNaN;
    if (aggregated) p.replicas = static_cast<int>(cell(r, replicas));
    out.points.push_back(p);
  }
  out.ok = true;
  return out;
}

PooledEstimate pool_replicas(const std::vector<double>& means, const std::vector<double>& ses) {
  PooledEstimate e;
  double sum = 0, se2 = 0;
  bool all_se = true;
  for (std::size_t i = 0; i < means.size(); ++i) {
    if (!std::isfinite(means[i])) continue;
    sum += means[i];
    ++e.count;
    const double s = i < ses.size() ? ses[i] : kNaN;
    if (std::isfinite(s)) se2 += s * s;
    else all_se = false;
  }
  if (e.count == 0) return e;
  const double n = e.count;
  e.mean = sum / n;
  const double propagated = all_se ? std::sqrt(se2) / n : kNaN;
  double between = kNaN;
  if (e.count >= 2) {
    double ss = 0;
    for (double m : means)
      if (std::isfinite(m)) ss += (m - e.mean) * (m - e.mean);
    between = std::sqrt(ss / (n - 1) / n);
  }
  e.std_error = std::isfinite(propagated) && std::isfinite(between) ? std::max(propagated, between)
                : std::isfinite(propagated)                          ? propagated
                                                                     : between;
  return e;
}

const char* flow_window_name(FlowWindow::By by) {
  return by == FlowWindow::By::kStress ? "stress" : "rate";
}

PhiGroups group_by_phi(const std::vector<TablePoint>& points, const FlowWindow& window) {
  struct Acc {
    double sum = 0, se2 = 0;
    bool all_se = true;
    std::vector<std::size_t> rows;
  };
  std::map<double, Acc> by_phi;
  for (const TablePoint& p : points) {
    const double x = window.by == FlowWindow::By::kStress ? p.sigma : p.rate;
    // The measured value of an imposed stress differs from it in the last digits (0.1 is
    // measured 0.0999999999999998): a bound counts within a relative 1e-9.
    if (!std::isfinite(x) || x < window.lo - 1e-9 * std::fabs(window.lo) ||
        x > window.hi + 1e-9 * std::fabs(window.hi))
      continue;
    Acc& a = by_phi[p.phi];
    a.sum += p.eta_r;
    if (std::isfinite(p.eta_r_se)) a.se2 += p.eta_r_se * p.eta_r_se;
    else a.all_se = false;
    a.rows.push_back(p.row);
  }
  PhiGroups g;
  for (const auto& [phi, a] : by_phi) {
    const double n = static_cast<double>(a.rows.size());
    JammingPoint jp;
    jp.phi = phi;
    jp.eta_r = a.sum / n;
    jp.eta_r_se = a.all_se ? std::sqrt(a.se2) / n : kNaN;
    g.points.push_back(jp);
    g.members.push_back(a.rows);
  }
  return g;
}

FittableGroups fittable_groups(const PhiGroups& all, double eta_floor) {
  FittableGroups f;
  for (std::size_t g = 0; g < all.points.size(); ++g) {
    if (std::isfinite(all.points[g].eta_r) && all.points[g].eta_r > eta_floor) {
      f.kept.points.push_back(all.points[g]);
      f.kept.members.push_back(all.members[g]);
    } else {
      f.left_out.push_back(g);
    }
  }
  return f;
}

std::vector<FlowPoint> flow_points(const std::vector<TablePoint>& points) {
  std::vector<FlowPoint> out;
  for (const TablePoint& p : points) out.push_back({p.phi, p.sigma, p.eta_r, p.eta_r_se});
  return out;
}

}  // namespace lfdem::analysis
