// The snapshot frame: particles, velocities and pair forces by source (see frame_fill.hpp).
#include "frame_fill.hpp"

#include <cmath>

namespace lfdem::detail {

namespace {

constexpr double kSixPi = 6 * M_PI;  // internal force -> sigma0 a_s^2

void push3(std::vector<double>& v, const Vec3& x) { v.insert(v.end(), {x.x(), x.y(), x.z()}); }

// Normal component and tangential vector of a force on i, in frame units.
void split(const Vec3& f, const Vec3& n, std::vector<double>& normal, std::vector<double>& tangential) {
  const double fn = f.dot(n);
  normal.push_back(kSixPi * fn);
  push3(tangential, kSixPi * (f - fn * n));
}

}  // namespace

void fill_frame(const ModelParams& model, const SimState& state, const Assembly& assembly,
                const Solution& sol, Frame& out) {
  const Particles& particles = state.particles;
  const int N = particles.n;
  const double g = sol.rate;
  out = Frame{};
  out.strain = state.strain;
  out.time = state.time;
  out.shear_rate = g;
  out.Lx = particles.box.Lx;
  out.Ly = particles.box.Ly;
  out.Lz = particles.box.Lz;
  out.shift = particles.box.shift;
  out.position.reserve(3 * N);
  out.displacement.reserve(3 * N);
  out.velocity.reserve(3 * N);
  out.angular_velocity.reserve(3 * N);
  for (int i = 0; i < N; ++i) {
    const Vec3& x = particles.x[i];
    push3(out.position, x);
    push3(out.displacement, particles.disp[i]);
    out.radius.push_back(particles.a[i]);
    out.species.push_back(particles.large[i] ? 1 : 0);
    const Eigen::Matrix<double, 6, 1> u = sol.U.segment<6>(6 * i);
    push3(out.velocity, Vec3(u[0] + g * x.z(), u[1], u[2]));
    push3(out.angular_velocity, Vec3(u[3], u[4] + 0.5 * g, u[5]));
  }

  // Each pair's resistance slot, if it resists (lubricated or in contact).
  const std::vector<int>& res_pair = assembly.resisting_pairs();
  std::vector<int> slot(state.pairs.size(), -1);
  for (std::size_t s = 0; s < res_pair.size(); ++s) slot[res_pair[s]] = static_cast<int>(s);
  const Mat3 Ehat = unit_shear_rate_tensor();
  const bool repulsion_on = model.debye_length > 0 && model.repulsion_amplitude > 0;
  const std::size_t P = state.pairs.size();
  for (auto* v : {&out.gap, &out.lubrication_normal, &out.contact_normal, &out.repulsion_normal}) v->reserve(P);
  for (std::size_t k = 0; k < P; ++k) {
    const Pair& p = state.pairs[k];
    const double ai = particles.a[p.i], aj = particles.a[p.j];
    out.pair_i.push_back(p.i);
    out.pair_j.push_back(p.j);
    out.contact_state.push_back(p.contact);
    out.gap.push_back(p.xi);
    push3(out.normal, p.n);
    Vec3 lub = Vec3::Zero(), contact = Vec3::Zero(), repulsion = Vec3::Zero();
    if (slot[k] >= 0) {
      const PairBlocks b = assembly.blocks(slot[k], p);
      const Vec3 resist =
          -(b.ii.topRows<3>() * sol.U.segment<6>(6 * p.i) + b.ij.topRows<3>() * sol.U.segment<6>(6 * p.j));
      if (p.contact == kNoContact) {
        Vec6 fi, fj;
        rfe_forces(assembly.coefficients()[slot[k]], p.n, Ehat, fi, fj);
        lub = resist + g * fi.head<3>();
      } else {
        contact = resist + g * dashpot_uinf_force(b, p, particles.x[p.i], particles.x[p.j], particles.box.Lz);
      }
    }
    if (p.contact != kNoContact) {
      const double abar = 0.5 * (ai + aj);
      contact += normal_spring_on_i(model.kn, abar, p.xi, p.n) + model.kt * abar * p.stretch;
    }
    if (repulsion_on) repulsion = repulsion_on_i(model.repulsion_amplitude, model.debye_length, ai, aj, p.r - ai - aj, p.n);
    split(lub, p.n, out.lubrication_normal, out.lubrication_tangential);
    split(contact, p.n, out.contact_normal, out.contact_tangential);
    out.repulsion_normal.push_back(kSixPi * repulsion.dot(p.n));
  }
}

}  // namespace lfdem::detail
