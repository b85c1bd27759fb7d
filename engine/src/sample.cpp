// The time-series columns: one entry per Sample member, in declaration order.
//
// The table is the single place that ties a member to its CSV name and unit; writers (the CSV
// here, the HDF5 result file in store/) iterate over it instead of naming members, so a new
// observable needs only its member and one line below.
#include "lfdem/sample.hpp"

namespace lfdem {

const std::vector<SampleColumn>& sample_columns() {
  // Units: "1" is dimensionless; viscosities and normal stress differences are relative to
  // eta0 gamma_dot (spec §1.6), hence also "1".
  static const std::vector<SampleColumn> columns = {
      {"strain", "1", &Sample::strain},
      {"time", "t0", &Sample::time},
      {"shear_rate", "gamma0_dot", &Sample::shear_rate},
      {"shear_stress", "sigma0", &Sample::shear_stress},
      {"eta_r", "1", &Sample::eta_r},
      {"eta_hydro", "1", &Sample::eta_hydro},
      {"eta_contact", "1", &Sample::eta_contact},
      {"eta_repulsion", "1", &Sample::eta_repulsion},
      {"N1", "1", &Sample::N1},
      {"N2", "1", &Sample::N2},
      {"pressure", "sigma0", &Sample::pressure},
      {"contacts_per_particle", "1", &Sample::contacts_per_particle},
      {"frictional_contacts_per_particle", "1", &Sample::frictional_contacts_per_particle},
      {"min_gap", "1", &Sample::min_gap},
      {"dt", "t0", &Sample::dt},
      {"msd_y_small", "a_s^2", &Sample::msd_y_small},
      {"msd_z_small", "a_s^2", &Sample::msd_z_small},
      {"msd_y_large", "a_s^2", &Sample::msd_y_large},
      {"msd_z_large", "a_s^2", &Sample::msd_z_large},
      {"eta_dashpot", "1", &Sample::eta_dashpot},
      {"sliding_contacts_per_particle", "1", &Sample::sliding_contacts_per_particle},
      {"pairs", "1", &Sample::pairs},
      {"max_velocity", "a_s gamma0_dot", &Sample::max_velocity},
      {"max_tangential_stretch", "a_s", &Sample::max_tangential_stretch},
      {"contact_pressure", "sigma0", &Sample::contact_pressure},
      {"steps", "1", &Sample::steps},
      {"contacts_per_particle_ss", "1", &Sample::contacts_per_particle_ss},
      {"contacts_per_particle_sl", "1", &Sample::contacts_per_particle_sl},
      {"contacts_per_particle_ll", "1", &Sample::contacts_per_particle_ll},
  };
  return columns;
}

}  // namespace lfdem
