// The lagged factor rescaled by the particles' diagonal blocks (SolverParams::rescale_blocks).
//
// The factor L L^T = P A0 P^T of an earlier matrix A0 preconditions CG on the current matrix A.
// When two particles close in, the lubrication between them grows as 1/gap, and their diagonal
// blocks grow with their off-diagonal block: A differs from A0 by a congruence on those
// particles more than by anything else. So the preconditioner is taken as M = S A0 S^T, with S
// block diagonal and S_i = C_i C0_i^-1 from the Cholesky factors A_ii = C_i C_i^T and
// A0_ii = C0_i C0_i^T: M has A's diagonal blocks (to the single precision T is kept in) and
// A0's couplings between them, carried along. M^-1 = T^T A0^-1 T with T = S^-1 = blockdiag(C0_i C_i^-1), lower triangular, so
// a preconditioner solve is z = T^T (L L^T)^-1 (T r): two 6x6 triangular products per particle
// around the factor's passes. M is symmetric positive definite for any nonsingular T, so CG's
// convergence and its acceptance bound (cg_tolerance on the true residual) are untouched; only
// the iteration count changes.
//
// Every particle's numbers depend on its own blocks alone; the team's two parts take halves of
// the particles, so the result is the same for any team size.
#pragma once

#include <vector>

#include "sym_matrix.hpp"
#include "thread_team.hpp"

namespace lfdem::detail {

class BlockRescaling {
 public:
  // A packed lower-triangular 6x6 matrix: entry (r, c), c <= r, at r (r + 1) / 2 + c.
  static constexpr int kPacked = 21;

  // The matrix just factorised (A0): keeps the Cholesky factor C0_i of each diagonal block.
  void set_factorised(const SymBlockMatrix& a0, ThreadTeam* team);
  // The matrix of the coming solves (A): T_i = C0_i C_i^-1. Needs set_factorised() on a matrix
  // of the same dimension first. A block whose Cholesky factor fails (not positive definite in
  // floating point) gets T_i = I.
  void set_current(const SymBlockMatrix& a, ThreadTeam* team);
  bool ready() const { return ready_; }
  // The particles whose T_i is not the identity (ascending): those whose diagonal block moved by
  // more than kMinChange of its largest entry since the factorisation.
  std::vector<int> rescaled() const;
  static constexpr double kMinChange = 1e-2;
  // out_c = T r_c (out_c may not alias r_c), and z_c = T^T z_c in place, for the k columns
  // c < k, each of 6 N entries (one hand-over to the team for all of them).
  void apply(int k, const double* const* r, double* const* out, ThreadTeam* team) const;
  void apply_transpose(int k, double* const* z, ThreadTeam* team) const;
 private:
  int particles_ = 0;
  // kPacked values a particle each, kept in single precision (0.25 KiB a particle; they shape
  // the preconditioner only, computed in double): C0_i (all zero where the block's factor
  // failed), the factorised matrix's diagonal blocks, and T_i of the rescaled particles.
  std::vector<float> c0_, a0_, t_;
  // The rescaled particles of each half, filled by that half's thread: each list on a cache line
  // of its own, so that the two threads' appends do not share one.
  struct alignas(64) Rescaled {
    std::vector<int> list;
  };
  Rescaled part_rescaled_[2];
  bool ready_ = false;
};

}  // namespace lfdem::detail
