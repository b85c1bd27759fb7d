// The frame's field tables (see lfdem/frame.hpp): the single list of its arrays.
#include "lfdem/frame.hpp"

namespace lfdem {

const std::vector<FrameField>& frame_particle_fields() {
  static const std::vector<FrameField> fields = {
      {"position", "a_s", 3, &Frame::position},
      {"displacement", "a_s", 3, &Frame::displacement},
      {"radius", "a_s", 1, &Frame::radius},
      {"velocity", "a_s/t0", 3, &Frame::velocity},
      {"angular_velocity", "1/t0", 3, &Frame::angular_velocity},
  };
  return fields;
}

const std::vector<FrameIntField>& frame_particle_int_fields() {
  static const std::vector<FrameIntField> fields = {{"species", &Frame::species}};
  return fields;
}

const std::vector<FrameField>& frame_pair_fields() {
  static const std::vector<FrameField> fields = {
      {"gap", "1", 1, &Frame::gap},
      {"normal", "1", 3, &Frame::normal},
      {"lubrication_normal", "sigma0 a_s^2", 1, &Frame::lubrication_normal},
      {"lubrication_tangential", "sigma0 a_s^2", 3, &Frame::lubrication_tangential},
      {"contact_normal", "sigma0 a_s^2", 1, &Frame::contact_normal},
      {"contact_tangential", "sigma0 a_s^2", 3, &Frame::contact_tangential},
      {"repulsion_normal", "sigma0 a_s^2", 1, &Frame::repulsion_normal},
  };
  return fields;
}

const std::vector<FrameIntField>& frame_pair_int_fields() {
  static const std::vector<FrameIntField> fields = {
      {"pair_i", &Frame::pair_i}, {"pair_j", &Frame::pair_j}, {"contact_state", &Frame::contact_state}};
  return fields;
}

}  // namespace lfdem
