// Column meanings (sample_docs.hpp). Units are sample_columns()'; "1" is dimensionless, and
// every eta and normal-stress-difference column is relative to eta0 gamma_dot.
#include "lfdem/sample_docs.hpp"

#include <algorithm>
#include <map>
#include <vector>

#include "lfdem/sample.hpp"

namespace lfdem {
namespace {

const std::map<std::string, std::string>& descriptions() {
  static const std::map<std::string, std::string> d = {
      {"strain", "accumulated shear strain (the x displacement per unit z, Lees-Edwards)"},
      {"time", "simulated time"},
      {"shear_rate", "shear rate gamma_dot (set under rate control, the response under stress control)"},
      {"shear_stress", "shear stress Sigma_xz (set under stress control, the response under rate control)"},
      {"eta_r", "relative viscosity Sigma_xz/(eta0 gamma_dot), solvent included; = eta_hydro + eta_contact + eta_repulsion + eta_dashpot"},
      {"eta_hydro", "hydrodynamic part of eta_r: lubrication stresslets of the imposed flow and the particle motion, plus the solvent"},
      {"eta_contact", "contact part of eta_r: springs and dashpot (xF and GU terms)"},
      {"eta_repulsion", "electrostatic (double-layer) repulsion part of eta_r (xF and GU)"},
      {"N1", "first normal stress difference (Sigma_xx - Sigma_zz)/(eta0 gamma_dot), like eta_r; N1 * shear_rate is the difference in sigma0, the unit of pressure"},
      {"N2", "second normal stress difference (Sigma_zz - Sigma_yy)/(eta0 gamma_dot), like N1 (N2 * shear_rate in sigma0)"},
      {"pressure", "particle pressure -tr(Sigma)/3 in sigma0, like shear_stress (not relative to eta0 gamma_dot as N1 and N2 are)"},
      {"contacts_per_particle", "contacts per particle, 2 (pairs in contact)/N: the mean contact number Z"},
      {"frictional_contacts_per_particle", "frictional contacts per particle, 2 (contacts when model.friction > 0)/N: equals contacts_per_particle with friction, 0 without"},
      {"min_gap", "smallest reduced gap xi = 2r/(a_i + a_j) - 2 over all pairs; negative: overlap (capped at model.lub_max_gap when no pair is in range)"},
      {"dt", "mean time step since the previous row"},
      {"msd_y_small", "mean squared displacement of the small particles along y (vorticity), from unwrapped positions since strain 0"},
      {"msd_z_small", "mean squared displacement of the small particles along z (gradient), from unwrapped positions since strain 0 (no MSD along x, the flow, where the affine advection dominates)"},
      {"msd_y_large", "as msd_y_small, for the large particles"},
      {"msd_z_large", "as msd_z_small, for the large particles"},
      {"eta_dashpot", "dashpot part of eta_r through the imposed velocity (GU of the dashpot's U-infinity velocity)"},
      {"sliding_contacts_per_particle", "sliding contacts per particle, 2 (contacts at the Coulomb limit)/N"},
      {"pairs", "interacting pairs (reduced gap below model.lub_max_gap)"},
      {"max_velocity", "largest non-affine translational speed, the norm of U'"},
      {"max_tangential_stretch", "largest tangential spring stretch (its norm) over the contacts"},
      {"contact_pressure", "contact part of the pressure, -tr(Sigma_contact)/3, in sigma0"},
      {"steps", "integration steps since strain 0"},
      {"contacts_per_particle_ss", "small-small contacts per particle, 2 (small-small pairs in contact)/N; the three pair types add up to contacts_per_particle"},
      {"contacts_per_particle_sl", "small-large contacts per particle, 2 (small-large pairs in contact)/N"},
      {"contacts_per_particle_ll", "large-large contacts per particle, 2 (large-large pairs in contact)/N"},
  };
  return d;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string column_description(const std::string& name) {
  const auto it = descriptions().find(name);
  return it == descriptions().end() ? std::string() : it->second;
}

std::string sample_columns_markdown() {
  std::string out = "| column | unit | meaning |\n|---|---|---|\n";
  for (const SampleColumn& c : sample_columns())
    out += std::string("| `") + c.name + "` | " + (std::string(c.unit) == "1" ? "" : c.unit) + " | " +
           column_description(c.name) + " |\n";
  return out;
}

std::string unknown_column_reason(const std::string& name) {
  std::string closest, all;
  std::size_t best = std::string::npos;
  for (const SampleColumn& c : sample_columns()) {
    const std::size_t d = edit_distance(name, c.name);
    if (d < best) {
      best = d;
      closest = c.name;
    }
    all += (all.empty() ? "" : ", ") + std::string(c.name);
  }
  return "unknown column " + name + " (closest: " + closest + "); the columns are " + all;
}

}  // namespace lfdem
