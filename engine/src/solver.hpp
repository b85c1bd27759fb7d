// Linear solvers for the symmetric positive definite resistance matrix. The CHOLMOD one is the
// production path; the dense Eigen one is the reference used by tests on small systems. Each
// solver owns its factor and workspaces, kept between calls; one instance per simulation, not
// thread-safe.
//
// The CHOLMOD solver can lag its factorisation (SolverParams::lagged_factor):
// factor() keeps the factor of an earlier matrix (of the same pattern, or of an earlier one:
// with SolverParams::lag_pattern_changes a new pattern is analysed at the next refactorisation,
// as CG reads the matrix and the factor only preconditions it), and solve() runs conjugate
// gradients on the new matrix preconditioned by that factor until every column reaches
// |b - A x| <= cg_tolerance |b| (true residual, checked after the recurrence converges). The
// next factor() refactors when the cost rule of SolverParams::factor_speed_ratio says the aging
// factor now costs more per solve than a fresh one would (a factorisation's flops, from the
// symbolic analysis, against those of the iterations it saves), or when a solve needed more than
// refactor_iterations iterations; one that has not converged after max_cg_iterations refactors
// at once and solves directly. CG starts from the extrapolation X_{k-1} + X_{k-2} - X_{k-3} of
// the last solutions of the same width (SolverParams::extrapolate_guess); the starting point
// changes only the iteration count,
// never the acceptance bound. The schedule depends only on the matrices (no clock enters it),
// so a run and its restored continuation agree once both start from reset().
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <string>

#include "lfdem/config.hpp"
#include "sym_matrix.hpp"

namespace lfdem::detail {

// Work done so far, for tests of the reuse and for the benchmark's table.
struct SolverCounters {
  long analyses = 0;         // symbolic analyses (orderings)
  long factorisations = 0;   // numeric factorisations
  long solves = 0;           // calls of solve()
  long cg_iterations = 0;    // summed over solves (each iteration covers all columns)
  long float_pivot_failures = 0;  // single-precision factorisations handed back to CHOLMOD
  double factor_seconds = 0; // wall time in analysis and numeric factorisation
  double solve_seconds = 0;  // wall time in solve()
};

class SymmetricSolver {
 public:
  virtual ~SymmetricSolver() = default;
  // Takes m as the matrix of the following solve() calls (m must outlive them and stay
  // unchanged). pattern_changed tells whether the sparsity pattern differs from the previous
  // call. Returns false and sets *error on failure (not positive definite, out of memory).
  virtual bool factor(const SymBlockMatrix& m, bool pattern_changed, std::string* error) = 0;
  // Solves m X = B for the last matrix given to factor(); B has one right-hand side per column.
  virtual bool solve(const Eigen::MatrixXd& B, Eigen::MatrixXd& X, std::string* error) = 0;
  // Forgets any lagged factor: the next factor() factorises its matrix afresh.
  virtual void reset() {}
  // Number of symbolic analyses done so far (for tests of the reuse).
  int analyses() const { return static_cast<int>(counters_.analyses); }
  const SolverCounters& counters() const { return counters_; }

 protected:
  SolverCounters counters_;
};

// team: runs the preconditioner's passes, the factorisation and CG's products (null: one
// thread; the results do not depend on it); its owner keeps it alive as long as the solver.
// Pins the BLAS to one thread first (pin_blas_threads).
std::unique_ptr<SymmetricSolver> make_cholmod_solver(const SolverParams& params = {}, ThreadTeam* team = nullptr);
// Sets OpenBLAS, when it is the process's BLAS, to one thread whatever OPENBLAS_NUM_THREADS
// says: its threads in the factorisation's sgemm made a factor, and so a run, depend on the
// machine's load at rounding level (a daemon's job and the same run in-process differed from
// strain 0.12 on) and a two-thread run 2x slower. Process-wide; serialised between callers.
void pin_blas_threads();
std::unique_ptr<SymmetricSolver> make_dense_solver();

}  // namespace lfdem::detail
