// The structure measures of a frame (lfdem/analysis/structure.hpp applied to lfdem::Frame):
// the layering order parameter of each species and contacts per particle by pair type. Used
// by the snapshot writer (attributes of each frame in snapshots.h5) and by the daemon's
// /structure route. Pure functions; thread-safe. Lengths in a_s.
#pragma once

#include <vector>

#include "lfdem/analysis/structure.hpp"
#include "lfdem/frame.hpp"

namespace lfdem::store {

struct FrameStructure {
  analysis::Layering small, large;  // psi along the gradient (z), per species
  analysis::ContactsByType contacts;
};

FrameStructure frame_structure(const Frame& frame);

// The scalar measures by name, in file order: psi_small, psi_large, layer_spacing_small,
// layer_spacing_large, psi_baseline_small, psi_baseline_large, count_small, count_large,
// contacts_ss, contacts_sl, contacts_ll.
struct StructureScalar {
  const char* name;
  double value;
};
std::vector<StructureScalar> structure_scalars(const FrameStructure& s);

// Adds one frame to partial g(r) accumulators (positions, species and the sheared box).
void add_to_pair_distribution(analysis::PairDistribution& g, const Frame& frame);

}  // namespace lfdem::store
