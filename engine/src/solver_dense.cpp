#include "solver.hpp"

namespace lfdem::detail {
namespace {

class DenseSolver final : public SymmetricSolver {
 public:
  bool factor(const SymBlockMatrix& m, bool pattern_changed, std::string* error) override {
    if (pattern_changed || counters_.analyses == 0) ++counters_.analyses;
    ++counters_.factorisations;
    llt_.compute(m.to_dense());
    if (llt_.info() != Eigen::Success) {
      *error = "dense Cholesky failed: matrix not positive definite";
      return false;
    }
    return true;
  }
  bool solve(const Eigen::MatrixXd& B, Eigen::MatrixXd& X, std::string*) override {
    ++counters_.solves;
    X = llt_.solve(B);
    return true;
  }

 private:
  Eigen::LLT<Eigen::MatrixXd> llt_;
};

}  // namespace

std::unique_ptr<SymmetricSolver> make_dense_solver() { return std::make_unique<DenseSolver>(); }

}  // namespace lfdem::detail
