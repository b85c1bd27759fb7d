// Building the plain state from a Configuration or an exported EngineState, and exporting it.
#include "sim_state.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <string>

#include "pair_update.hpp"

namespace lfdem::detail {

namespace {

// What both constructions derive from the radii and the control.
void init_derived(const RunConfig& cfg, SimState& s) {
  Particles& p = s.particles;
  const double amin = *std::min_element(p.a.begin(), p.a.end());
  p.large.resize(p.n);
  for (int i = 0; i < p.n; ++i) p.large[i] = p.a[i] > amin * (1 + 1e-6);
  if (cfg.control.mode == ControlMode::Rate) s.rate = cfg.control.value;
}

}  // namespace

SimState state_from_configuration(const RunConfig& cfg, const Configuration& conf) {
  if (auto e = check_configuration(conf); !e.empty()) throw std::invalid_argument("configuration: " + e);
  SimState s;
  Particles& p = s.particles;
  p.n = conf.size();
  p.x.resize(p.n);
  for (int i = 0; i < p.n; ++i) p.x[i] = Vec3(conf.positions[i][0], conf.positions[i][1], conf.positions[i][2]);
  p.a = conf.radii;
  p.disp.assign(p.n, Vec3::Zero());
  p.box.Lx = conf.box[0];
  p.box.Ly = conf.box[1];
  p.box.Lz = conf.box[2];
  p.box.shift = conf.lees_edwards_shift;
  s.rng.seed(cfg.seed);
  init_derived(cfg, s);
  s.dt = cfg.integrator.fixed_dt > 0 ? cfg.integrator.fixed_dt : cfg.integrator.initial_dt;
  s.output_index = 1;  // the strain-0 row (sample_now) is row 0 of every run
  PairSearchWork work;
  search_pairs(p, cfg.model, s.pairs, work);
  return s;
}

SimState state_from_export(const RunConfig& cfg, const EngineState& st) {
  if (st.version != EngineState::kVersion)
    throw std::invalid_argument("state: unsupported version " + std::to_string(st.version));
  SimState s;
  Particles& p = s.particles;
  p.n = static_cast<int>(st.radii.size());
  const int N = p.n;
  const size_t P = st.pair_i.size();
  if (N < 1) throw std::invalid_argument("state: no particles");
  if (std::string e = state_length_error(st); !e.empty())
    throw std::invalid_argument("state: inconsistent array sizes: " + e);
  p.x.resize(N);
  p.disp.resize(N);
  p.a = st.radii;
  for (int i = 0; i < N; ++i) {
    p.x[i] = Vec3(st.positions[3 * i], st.positions[3 * i + 1], st.positions[3 * i + 2]);
    p.disp[i] = Vec3(st.displacement[3 * i], st.displacement[3 * i + 1], st.displacement[3 * i + 2]);
  }
  p.box.Lx = st.box[0];
  p.box.Ly = st.box[1];
  p.box.Lz = st.box[2];
  p.box.shift = st.lees_edwards_shift;
  s.strain = st.strain;
  s.time = st.time;
  s.dt = st.dt;
  s.rate = st.shear_rate;
  s.max_slip = st.max_contact_velocity;
  s.steps = st.steps;
  s.output_index = st.output_index;
  init_derived(cfg, s);
  s.pairs.resize(P);
  for (size_t k = 0; k < P; ++k) {
    Pair& q = s.pairs[k];
    q.i = st.pair_i[k];
    q.j = st.pair_j[k];
    if (q.i < 0 || q.j <= q.i || q.j >= N) throw std::invalid_argument("state: bad pair indices");
    if (k > 0 && !(s.pairs[k - 1].i < q.i || (s.pairs[k - 1].i == q.i && s.pairs[k - 1].j < q.j)))
      throw std::invalid_argument("state: pairs not sorted");
    q.cutoff = pair_cutoff(p.a[q.i], p.a[q.j], cfg.model.lub_max_gap);
    q.contact = st.pair_contact[k];
    q.stretch = Vec3(st.pair_stretch[3 * k], st.pair_stretch[3 * k + 1], st.pair_stretch[3 * k + 2]);
    q.stretch_start = q.stretch;
    refresh_pair_geometry(p, q);
  }
  if (!st.rng_state.empty()) {
    std::istringstream in(st.rng_state);
    in >> s.rng;
    if (!in) throw std::invalid_argument("state: unreadable random generator state");
  }
  return s;
}

EngineState export_state(const SimState& s) {
  const Particles& p = s.particles;
  EngineState st;
  st.positions.resize(3 * p.n);
  st.displacement.resize(3 * p.n);
  for (int i = 0; i < p.n; ++i)
    for (int c = 0; c < 3; ++c) {
      st.positions[3 * i + c] = p.x[i][c];
      st.displacement[3 * i + c] = p.disp[i][c];
    }
  st.radii = p.a;
  st.box = {p.box.Lx, p.box.Ly, p.box.Lz};
  st.lees_edwards_shift = p.box.shift;
  st.strain = s.strain;
  st.time = s.time;
  st.dt = s.dt;
  st.shear_rate = s.rate;
  st.max_contact_velocity = s.max_slip;
  st.steps = s.steps;
  st.output_index = s.output_index;
  for (const Pair& q : s.pairs) {
    st.pair_i.push_back(q.i);
    st.pair_j.push_back(q.j);
    st.pair_contact.push_back(q.contact);
    for (int c = 0; c < 3; ++c) st.pair_stretch.push_back(q.stretch[c]);
  }
  std::ostringstream os;
  os << s.rng;
  st.rng_state = os.str();
  return st;
}

}  // namespace lfdem::detail
