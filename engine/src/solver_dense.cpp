#include "solver.hpp"

namespace lfdem::detail {
namespace {

class DenseSolver final : public SymmetricSolver {
 public:
  bool factor(const SymBlockMatrix& m, bool pattern_changed, std::string* error) override {
    if (pattern_changed || analyses_ == 0) ++analyses_;
    llt_.compute(m.to_dense());
    if (llt_.info() != Eigen::Success) {
      *error = "dense Cholesky failed: matrix not positive definite";
      return false;
    }
    return true;
  }
  void solve(const Eigen::MatrixXd& B, Eigen::MatrixXd& X) override { X = llt_.solve(B); }
  int analyses() const override { return analyses_; }

 private:
  Eigen::LLT<Eigen::MatrixXd> llt_;
  int analyses_ = 0;
};

}  // namespace

std::unique_ptr<SymmetricSolver> make_dense_solver() { return std::make_unique<DenseSolver>(); }

}  // namespace lfdem::detail
