// The output row: stress by source and the derived viscosities (spec §8), contacts, gaps, MSD.
#include "sample_fill.hpp"

#include <algorithm>
#include <cmath>

#include "stress.hpp"

namespace lfdem::detail {

namespace {
constexpr double kSixPi = 6 * M_PI;
constexpr double kEta0 = 1 / kSixPi;  // solvent viscosity in internal units
}  // namespace

void fill_sample(const ModelParams& model, const SimState& state, const Assembly& assembly,
                 const Solution& sol, double mean_dt, Sample& out) {
  const Particles& particles = state.particles;
  const int N = particles.n;
  const StressBySource stress(model, particles, state.pairs, assembly);
  const Mat3 Ehat = unit_shear_rate_tensor();
  const double V = particles.box.volume();
  const double g = sol.rate;
  const Eigen::MatrixXd& X = sol.by_source;
  const Mat3 contact = (stress.gu(X.col(0)) + stress.dashpot(sol.U, g) + stress.springs()) / V;
  const Mat3 dashpot = stress.gu(g * X.col(3)) / V;
  const Mat3 hydro = (stress.gu(g * X.col(2)) + g * stress.me()) / V + 2 * kEta0 * g * Ehat;
  const Mat3 repulsion = (stress.gu(X.col(1)) + stress.repulsion()) / V;
  const Mat3 total = contact + dashpot + hydro + repulsion;
  auto xz = [](const Mat3& s) { return 0.5 * (s(0, 2) + s(2, 0)); };
  auto eta = [&](const Mat3& s) { return kSixPi * xz(s) / g; };
  out.strain = state.strain;
  out.time = state.time;
  out.shear_rate = g;
  out.shear_stress = kSixPi * xz(total);
  out.eta_r = eta(total);
  out.eta_hydro = eta(hydro);
  out.eta_contact = eta(contact);
  out.eta_repulsion = eta(repulsion);
  out.eta_dashpot = eta(dashpot);
  out.N1 = kSixPi * (total(0, 0) - total(2, 2)) / g;
  out.N2 = kSixPi * (total(2, 2) - total(1, 1)) / g;
  out.pressure = -kSixPi * total.trace() / 3;
  out.contact_pressure = -kSixPi * contact.trace() / 3;
  int contacts = 0, frictional = 0, sliding = 0;
  int by_type[3] = {0, 0, 0};  // ss, sl, ll
  double min_gap = model.lub_max_gap, max_stretch = 0;
  for (const Pair& p : state.pairs) {
    min_gap = std::min(min_gap, p.xi);
    if (p.contact == kNoContact) continue;
    ++contacts;
    ++by_type[(particles.large[p.i] ? 1 : 0) + (particles.large[p.j] ? 1 : 0)];
    if (model.friction > 0) ++frictional;
    if (p.contact == kSliding && model.friction > 0) ++sliding;
    max_stretch = std::max(max_stretch, p.stretch.norm());
  }
  out.contacts_per_particle = 2.0 * contacts / N;
  out.frictional_contacts_per_particle = 2.0 * frictional / N;
  out.sliding_contacts_per_particle = 2.0 * sliding / N;
  out.contacts_per_particle_ss = 2.0 * by_type[0] / N;
  out.contacts_per_particle_sl = 2.0 * by_type[1] / N;
  out.contacts_per_particle_ll = 2.0 * by_type[2] / N;
  out.min_gap = min_gap;
  out.pairs = static_cast<double>(state.pairs.size());
  out.max_tangential_stretch = max_stretch;
  double vmax = 0;
  for (int i = 0; i < N; ++i) vmax = std::max(vmax, sol.U.segment<3>(6 * i).norm());
  out.max_velocity = vmax;
  out.dt = mean_dt;
  out.steps = static_cast<double>(state.steps);
  // Mean square displacement, small and large particles apart.
  double sy[2] = {0, 0}, sz[2] = {0, 0};
  int cnt[2] = {0, 0};
  for (int i = 0; i < N; ++i) {
    const int s = particles.large[i] ? 1 : 0;
    const Vec3& d = particles.disp[i];
    sy[s] += d.y() * d.y();
    sz[s] += d.z() * d.z();
    ++cnt[s];
  }
  out.msd_y_small = cnt[0] ? sy[0] / cnt[0] : 0;
  out.msd_z_small = cnt[0] ? sz[0] / cnt[0] : 0;
  out.msd_y_large = cnt[1] ? sy[1] / cnt[1] : 0;
  out.msd_z_large = cnt[1] ? sz[1] / cnt[1] : 0;
}

}  // namespace lfdem::detail
