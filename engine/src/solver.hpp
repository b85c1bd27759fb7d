// Linear solvers for the symmetric positive definite resistance matrix. The CHOLMOD one is the
// production path (supernodal Cholesky, symbolic analysis reused while the pattern is
// unchanged); the dense Eigen one is the reference used by tests on small systems. Each solver
// owns its workspace; one instance per simulation, not thread-safe.
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <string>

#include "sym_matrix.hpp"

namespace lfdem::detail {

class SymmetricSolver {
 public:
  virtual ~SymmetricSolver() = default;
  // Factorises m. pattern_changed tells whether the sparsity pattern differs from the previous
  // call. Returns false and sets *error on failure (not positive definite, out of memory).
  virtual bool factor(const SymBlockMatrix& m, bool pattern_changed, std::string* error) = 0;
  // Solves m X = B for the last factorised m; B has one right-hand side per column.
  virtual void solve(const Eigen::MatrixXd& B, Eigen::MatrixXd& X) = 0;
  // Number of symbolic analyses done so far (for tests of the reuse).
  virtual int analyses() const = 0;
};

std::unique_ptr<SymmetricSolver> make_cholmod_solver();
std::unique_ptr<SymmetricSolver> make_dense_solver();

}  // namespace lfdem::detail
