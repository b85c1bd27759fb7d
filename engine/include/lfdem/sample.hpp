// One time-series row: the observables at an output point. Plain data.
#pragma once

#include <string>
#include <vector>

namespace lfdem {

struct Sample {
  double strain = 0;            // cumulated strain
  double time = 0;              // t0
  double shear_rate = 0;        // gamma0_dot
  double shear_stress = 0;      // sigma0
  double eta_r = 0;             // Sigma_xz/(eta0 gamma_dot), solvent included
  double eta_hydro = 0;         // hydrodynamic part (GU of the E-flow velocity + ME + solvent)
  double eta_contact = 0;       // contact springs and dashpot (xF + GU of spring velocity)
  double eta_repulsion = 0;     // repulsion (xF + GU)
  double N1 = 0;                // (Sxx - Szz)/(eta0 gamma_dot)
  double N2 = 0;                // (Szz - Syy)/(eta0 gamma_dot)
  double pressure = 0;          // -tr(Sigma)/3 in sigma0
  double contacts_per_particle = 0;
  double frictional_contacts_per_particle = 0;
  double min_gap = 0;           // smallest reduced gap xi over all pairs (negative = overlap)
  double dt = 0;                // mean time step since the previous row, t0
  double msd_y_small = 0;       // a_s^2, from the unwrapped displacement since strain 0
  double msd_z_small = 0;
  double msd_y_large = 0;
  double msd_z_large = 0;
  // Extra columns, after the contract ones.
  double eta_dashpot = 0;       // GU of the dashpot's U-infinity velocity
  double sliding_contacts_per_particle = 0;
  double pairs = 0;             // number of interacting pairs
  double max_velocity = 0;      // max |U'| (translational, non-affine)
  double max_tangential_stretch = 0;
  double contact_pressure = 0;  // -tr/3 of the contact group, sigma0
  double steps = 0;             // integration steps since strain 0
  // Contacts per particle by pair type (small-small, small-large, large-large): 2 n_type / N,
  // so the three add up to contacts_per_particle (the split of the structure measures,
  // lfdem/analysis/structure.hpp contacts_by_type, which snapshots.h5 carries per frame).
  double contacts_per_particle_ss = 0;
  double contacts_per_particle_sl = 0;
  double contacts_per_particle_ll = 0;
};

struct SampleColumn {
  const char* name;
  const char* unit;
  double Sample::*member;
};

// All columns, in CSV order; the first is "strain".
const std::vector<SampleColumn>& sample_columns();

}  // namespace lfdem
