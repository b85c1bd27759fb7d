// One snapshot of the particles and their interactions at an output point: plain data, read
// by the snapshot writers (store/), the exporters and the structure measures. The fields are
// tables (frame_particle_fields, frame_pair_fields) naming each array once with its unit, so
// the HDF5 file, the JSON reply and the exports iterate over them.
//
// Units as in the time series: lengths a_s, time t0, velocities a_s/t0, angular velocities
// 1/t0, forces sigma0 a_s^2 (the force that the stress unit sigma0 puts on an area a_s^2;
// 6 pi times the engine's internal force unit). Axes: flow x, vorticity y, gradient z.
#pragma once

#include <cstdint>
#include <vector>

namespace lfdem {

// Contact state of a pair, as the time series counts them.
enum class FrameContact : std::int32_t { kNone = 0, kStatic = 1, kSliding = 2 };

struct Frame {
  double strain = 0, time = 0;
  double shear_rate = 0;             // 1/t0, the rate of the output row
  double Lx = 0, Ly = 0, Lz = 0;     // a_s
  double shift = 0;                  // Lees-Edwards offset of the image above, along x, a_s

  // Per particle (3 components interleaved for vectors: x0 y0 z0 x1 ...).
  std::vector<double> position;          // wrapped into the box, bit-equal to the state's
  std::vector<double> displacement;      // unwrapped, since strain 0
  std::vector<double> radius;
  std::vector<double> velocity;          // total (affine gamma_dot z e_x plus non-affine)
  std::vector<double> angular_velocity;  // total (affine gamma_dot/2 e_y plus non-affine)
  std::vector<std::int32_t> species;     // 0 small, 1 large (radius above the smallest)

  // Per interacting pair (every pair within its interaction range), i < j.
  std::vector<std::int32_t> pair_i, pair_j;
  std::vector<std::int32_t> contact_state;  // FrameContact
  std::vector<double> gap;                  // reduced gap 2r/(a_i+a_j) - 2 (negative: overlap)
  std::vector<double> normal;               // unit vector from i to j (3 per pair)
  // Forces on i from the pair by source: the normal component F_i . normal (negative when it
  // pushes i away from j) and the tangential vector F_i - (F_i . normal) normal (3 per pair).
  // The force on j is the opposite.
  std::vector<double> lubrication_normal, lubrication_tangential;
  std::vector<double> contact_normal, contact_tangential;  // springs and dashpot
  std::vector<double> repulsion_normal;

  std::size_t particles() const { return radius.size(); }
  std::size_t pairs() const { return pair_i.size(); }
};

struct FrameField {
  const char* name;
  const char* unit;
  int width;  // components per particle or pair: 1 or 3
  std::vector<double> Frame::*member;
};
struct FrameIntField {
  const char* name;
  std::vector<std::int32_t> Frame::*member;
};

// The per-particle and per-pair arrays, each once, in file order.
const std::vector<FrameField>& frame_particle_fields();
const std::vector<FrameIntField>& frame_particle_int_fields();
const std::vector<FrameField>& frame_pair_fields();
const std::vector<FrameIntField>& frame_pair_int_fields();

}  // namespace lfdem
