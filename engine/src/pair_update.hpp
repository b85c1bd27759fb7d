// The pair list's upkeep (spec §2, §4, §7.2): the search that merges newly found pairs into the
// list after each step, each pair's geometry, and the per-sub-step update of slip, tangential
// stretch, contact on/off and Coulomb sliding. These read the particles and write only the
// pairs handed to them; the integrator is their one caller in the step loop.
//
// Functions of their arguments (the search's workspaces aside), thread-safe on distinct lists.
// Given a team, each shares its loops over the pairs (and the search over the particles) in
// kPairParts fixed parts, whatever the team's size, and joins the parts in order: the lists are
// the same with or without a team. Units: lengths a_s, velocities a_s/t0, rates 1/t0, time t0.
#pragma once

#include <vector>

#include "geometry.hpp"
#include "lfdem/config.hpp"
#include "sim_state.hpp"
#include "thread_team.hpp"

namespace lfdem::detail {

// Minimum-image vector, pair flag, distance, normal and reduced gap of p at the particles.
void refresh_pair_geometry(const Particles& particles, Pair& p);

// Workspaces of search_pairs, kept by its caller between steps so that the search and the merge
// allocate only when the pair list outgrows them.
inline constexpr int kPairParts = 2;

struct PairSearchWork {
  PairSearch search;
  std::vector<Pair> merged;
  std::vector<FoundPair> parts[kPairParts];  // the candidates' filter, by part
  // Candidates: the pairs within their cutoff widened by kSearchSkin (reduced gap) at the last
  // cell search, with the displacements and Lees-Edwards shift of then. While every particle
  // has moved less than a quarter of the skin's width (of the smallest radius) and the shift
  // has changed by less than half of it, no pair outside the candidates can be within its
  // cutoff, so the search filters the candidates instead of rebuilding the cell lists; the
  // result is the same list.
  std::vector<FoundPair> candidates, found;
  std::vector<Vec3> disp_then;
  double shift_then = 0;
  bool valid = false;
};
inline constexpr double kSearchSkin = 0.2;

// Replaces `pairs` by all pairs within their cutoff at the particles' positions, sorted by
// (i, j): a pair already listed keeps its entry (contact state, stretch); a new one gets its
// geometry, and a contact with Coulomb's limit applied if it overlaps.
void search_pairs(const Particles& particles, const ModelParams& model, std::vector<Pair>& pairs,
                  PairSearchWork& work, ThreadTeam* team = nullptr);

// Updates every pair after a move of duration dt with the total velocities vel/omega and shear
// rate `rate` of that move: the stretch of each contact from its value at the start of the step,
// the geometry, contact on/off and Coulomb's limit. Pairs beyond their cutoff leave the list.
// Returns the largest slip speed of the contacts that remain.
double update_pairs(const Particles& particles, const ModelParams& model,
                    const std::vector<Vec3>& vel, const std::vector<Vec3>& omega, double rate,
                    double dt, std::vector<Pair>& pairs, ThreadTeam* team = nullptr);

}  // namespace lfdem::detail
