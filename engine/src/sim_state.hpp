// The plain state of one simulation: the particles (positions, unwrapped displacements, radii,
// the Lees-Edwards box), the pair list with each pair's contact state and tangential stretch,
// and the run's clock (strain, time, time step, rate, step and row counters, random generator).
// Plain data with no behaviour beyond building it from a Configuration or an EngineState and
// exporting it back; the computes (pair_update, assembly, force_balance) read it, the
// integrator alone writes it, the observers (stress, sample_fill) only read it.
//
// Not thread-safe (plain data, one per simulation). Internal units: 6 pi eta0 = 1, lengths a_s,
// forces F_R*, time t0; rates 1/t0, velocities a_s/t0, stretches a_s.
#pragma once

#include <Eigen/Dense>
#include <cstdint>
#include <random>
#include <vector>

#include "geometry.hpp"
#include "lfdem/config.hpp"
#include "lfdem/configuration.hpp"
#include "lfdem/state.hpp"

namespace lfdem::detail {

using Mat3 = Eigen::Matrix3d;

enum ContactState : int { kNoContact = 0, kStatic = 1, kSliding = 2 };

struct Pair {
  int i = 0, j = 0;
  double cutoff = 0;
  // Geometry, refreshed at every pair update.
  Vec3 rvec = Vec3::Zero();  // x_j - x_i, minimum image
  Vec3 n = Vec3::UnitX();
  double r = 0;
  double xi = 0;  // reduced gap 2r/(a_i+a_j) - 2
  int m = 0;      // Lees-Edwards pair flag
  // Contact.
  int contact = kNoContact;
  Vec3 stretch = Vec3::Zero();        // tangential spring stretch xi_t (dimensional)
  Vec3 stretch_start = Vec3::Zero();  // its value at the start of the step (PC corrector)
  double slip_speed = 0;              // |v_s| of the latest update
  bool resisting(bool lub_on) const { return contact != kNoContact || (lub_on && xi > 0); }
};

struct Particles {
  int n = 0;
  std::vector<Vec3> x;       // wrapped positions
  std::vector<Vec3> disp;    // unwrapped displacement since strain 0
  std::vector<double> a;     // radii
  std::vector<char> large;   // radius above the smallest one (the MSD split)
  Box box;
};

struct SimState {
  Particles particles;
  std::vector<Pair> pairs;  // sorted by (i, j), each with r < its cutoff
  double strain = 0, time = 0;
  double dt = 0;        // the latest step's (or the initial) time step
  double rate = 0;      // gamma_dot of the latest step's predictor, or the imposed rate
  double max_slip = 0;  // largest contact slip speed of the latest pair update (enters dt)
  std::uint64_t steps = 0, output_index = 0;
  std::mt19937_64 rng;
};

// The strain-rate tensor of unit simple shear, E-hat = sym(e_x e_z).
inline Mat3 unit_shear_rate_tensor() {
  Mat3 e;
  e << 0, 0, 0.5, 0, 0, 0, 0.5, 0, 0;
  return e;
}

// A new run at strain 0 (row 0 is its strain-0 sample), with its pairs searched. cfg must
// be valid; throws std::invalid_argument naming the problem if conf is not.
SimState state_from_configuration(const RunConfig& cfg, const Configuration& conf);
// A continuation from an exported state. cfg must be valid; throws std::invalid_argument if
// the state is inconsistent (version, array lengths, pair order, random state).
SimState state_from_export(const RunConfig& cfg, const EngineState& st);
EngineState export_state(const SimState& s);

}  // namespace lfdem::detail
