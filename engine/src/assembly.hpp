// Assembly of the force balance at one configuration (spec §3, §4.6, §6): the resistance matrix
// R_FU (Stokes drag on the diagonal plus one lubrication or dashpot block set per resisting
// pair) and the four right-hand sides (spring, repulsion, E-infinity flow at unit rate, dashpot
// U-infinity at unit rate). Reads the particles and pairs, never writes them.
//
// Owns the matrix, its block pattern (the resisting pairs plus those within
// solver.pattern_skin beyond the pair range, rebuilt only when a resisting pair falls outside
// it), and the resisting slots of the latest assembly (pair index, pattern block, resistance
// coefficients; the 6x6 blocks are made again on demand), which the stress sums read. Not
// thread-safe; one per simulation.
// Internal units: 6 pi eta0 = 1, lengths a_s, forces F_R*, velocities a_s/t0.
#pragma once

#include <Eigen/Dense>
#include <utility>
#include <vector>

#include "geometry.hpp"
#include "lfdem/config.hpp"
#include "pair_laws.hpp"
#include "sim_state.hpp"
#include "sym_matrix.hpp"

namespace lfdem::detail {

// Force on i of -R_dash . U_inf at unit rate (spec §4.6): the i force row applied to the affine
// velocities of the pair, with the Lees-Edwards offset for j.
Vec3 dashpot_uinf_force(const PairBlocks& b, const Pair& p, const Vec3& xi, const Vec3& xj,
                        double Lz);

class Assembly {
 public:
  // team: shares the resisting slots' coefficients and blocks (null: one thread; it must
  // outlive the assembly). The matrix is the same either way.
  explicit Assembly(const RunConfig& cfg, ThreadTeam* team = nullptr);

  // Assembles R_FU at the state. Returns true when the pattern changed (the solver analyses
  // the new one before its next factorisation).
  bool assemble(const Particles& particles, const std::vector<Pair>& pairs);
  // The right-hand sides at the state of the latest assemble(), one column per source:
  // spring, repulsion, E-flow (unit rate), dashpot U-inf (unit rate). B is resized to 6N x 4
  // (kept storage when it already has that size). By the assembly's two parts on the team:
  // part 1's sums (rows of particles from the split on) go to a buffer of their own, added to
  // part 0's in a fixed order, so B is the same for any team.
  void build_rhs(const Particles& particles, const std::vector<Pair>& pairs,
                 Eigen::MatrixXd& B);
  // The next assemble() rebuilds the pattern (start of an output interval).
  void invalidate_pattern() { pattern_valid_ = false; }

  const SymBlockMatrix& matrix() const { return R_; }
  // The resisting slots of the latest assemble(): pair index into the pair list, and that
  // pair's resistance coefficients and blocks (dashpot for a contact, else lubrication).
  // The blocks are made again from the coefficients when asked for (p: the slot's pair, at
  // the assembled state), not kept: 864 bytes a slot, which only the contacts' dashpot sums
  // and the frames read, written twice a step.
  const std::vector<int>& resisting_pairs() const { return res_pair_; }
  // The latest assemble()'s two parts, which the right-hand sides and stress control's sums
  // share with the assembly so that on a team of two each core reads and writes its own
  // part's pairs and slots only (a line the other core has read since costs a transfer when it
  // is written: engine/README.md, "Threads"). Part 0 is the pairs, and resisting slots, of the
  // particles before `split`; part 1 the rest, whose pairs have both particles at or after it.
  // The parts depend on the pairs alone, never on the team.
  struct Parts {
    int split = 0;
    std::size_t pair_begin[3] = {0, 0, 0};  // part t: pairs [pair_begin[t], pair_begin[t + 1])
    std::size_t slot_begin[3] = {0, 0, 0};  // part t: slots [slot_begin[t], slot_begin[t + 1])
  };
  const Parts& parts() const { return parts_; }
  const std::vector<PairResistance>& coefficients() const { return res_coeff_; }
  PairBlocks blocks(std::size_t slot, const Pair& p) const { return resistance_blocks(res_coeff_[slot], p.n); }
  // Wall time in assemble() and build_rhs() so far.
  double seconds() const { return seconds_; }

 private:
  void rebuild_pattern(const Particles& particles, const std::vector<Pair>& pairs);

  ModelParams model_;
  ThreadTeam* team_;
  double pattern_skin_ = 0;
  double beta_n_ = 0, beta_t_ = 0;  // dashpot coefficients (spec §4.6)
  Mat3 Ehat_;
  SymBlockMatrix R_;
  std::vector<std::pair<int, int>> pattern_;   // pairs with a block in R_
  std::vector<std::pair<int, int>> resisting_;  // rebuild_pattern's workspace
  PairSearch near_search_;                      // the search of the skin's pairs
  bool pattern_valid_ = false;
  std::vector<int> res_pair_;                  // pair index of each resistance slot
  std::vector<int> res_block_;                 // pattern_ index of each resistance slot
  std::vector<PairResistance> res_coeff_;      // per resistance slot
  Parts parts_;
  Eigen::MatrixXd rhs_part_;  // part 1's right-hand sides (rows from 6 split on) in its top rows
  double seconds_ = 0;
};

}  // namespace lfdem::detail
