// Structure measures of a frame (see frame_structure.hpp).
#include "lfdem/store/frame_structure.hpp"

namespace lfdem::store {

namespace {

// The species as the analysis functions take it: large[k] for particle k.
std::vector<char> large_flags(const Frame& f) {
  std::vector<char> large(f.particles());
  for (std::size_t i = 0; i < large.size(); ++i) large[i] = f.species[i] != 0;
  return large;
}

}  // namespace

FrameStructure frame_structure(const Frame& f) {
  FrameStructure out;
  const std::vector<char> large = large_flags(f);
  std::vector<double> z[2];
  double radius[2] = {0, 0};
  for (std::size_t i = 0; i < f.particles(); ++i) {
    const int s = large[i] ? 1 : 0;
    z[s].push_back(f.position[3 * i + 2]);
    radius[s] = f.radius[i];
  }
  out.small = analysis::layering(z[0], f.Lz, radius[0] > 0 ? radius[0] : 1.0);
  out.large = analysis::layering(z[1], f.Lz, radius[1] > 0 ? radius[1] : 1.0);
  std::vector<std::pair<int, int>> contacts;
  for (std::size_t k = 0; k < f.pairs(); ++k)
    if (f.contact_state[k] != static_cast<std::int32_t>(FrameContact::kNone))
      contacts.emplace_back(f.pair_i[k], f.pair_j[k]);
  out.contacts = analysis::contacts_by_type(large, contacts);
  return out;
}

std::vector<StructureScalar> structure_scalars(const FrameStructure& s) {
  return {{"psi_small", s.small.psi},
          {"psi_large", s.large.psi},
          {"layer_spacing_small", s.small.spacing},
          {"layer_spacing_large", s.large.spacing},
          {"psi_baseline_small", s.small.random_baseline},
          {"psi_baseline_large", s.large.random_baseline},
          {"count_small", static_cast<double>(s.small.count)},
          {"count_large", static_cast<double>(s.large.count)},
          {"contacts_ss", s.contacts.ss},
          {"contacts_sl", s.contacts.sl},
          {"contacts_ll", s.contacts.ll}};
}

void add_to_pair_distribution(analysis::PairDistribution& g, const Frame& f) {
  g.add_frame(f.position, large_flags(f), analysis::ShearedBox{f.Lx, f.Ly, f.Lz, f.shift});
}

}  // namespace lfdem::store
