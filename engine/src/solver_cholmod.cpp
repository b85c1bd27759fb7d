#include <cholmod.h>

#include <cstring>

#include "solver.hpp"

namespace lfdem::detail {
namespace {

class CholmodSolver final : public SymmetricSolver {
 public:
  CholmodSolver() {
    cholmod_start(&common_);
    common_.print = 0;  // the engine never prints; failures come back as errors
  }
  ~CholmodSolver() override {
    release();
    if (Y_) cholmod_free_dense(&Y_, &common_);
    if (E_) cholmod_free_dense(&E_, &common_);
    cholmod_finish(&common_);
  }

  bool factor(const SymBlockMatrix& m, bool pattern_changed, std::string* error) override {
    const auto& p = m.column_pointers();
    const auto& ri = m.row_indices();
    const auto& v = m.values();
    const size_t n = m.dimension();
    if (pattern_changed || !A_ || A_->nrow != n || A_->nzmax != ri.size()) {
      release();
      A_ = cholmod_allocate_sparse(n, n, ri.size(), /*sorted=*/1, /*packed=*/1, /*stype=*/-1,
                                   CHOLMOD_REAL, &common_);
      if (!A_) return fail(error, "cholmod_allocate_sparse failed");
      std::memcpy(A_->p, p.data(), sizeof(int) * (n + 1));
      std::memcpy(A_->i, ri.data(), sizeof(int) * ri.size());
      std::memcpy(A_->x, v.data(), sizeof(double) * v.size());
      if (!analyze()) return fail(error, "cholmod_analyze failed");
    } else {
      std::memcpy(A_->x, v.data(), sizeof(double) * v.size());
    }
    if (factorize()) return true;
    // Retry once with a simplicial factorisation, as the reference does.
    common_.supernodal = CHOLMOD_SIMPLICIAL;
    cholmod_free_factor(&L_, &common_);
    const bool ok = analyze() && factorize();
    common_.supernodal = CHOLMOD_AUTO;
    if (!ok) return fail(error, "CHOLMOD factorisation failed: resistance matrix not positive definite");
    return true;
  }

  void solve(const Eigen::MatrixXd& B, Eigen::MatrixXd& X) override {
    cholmod_dense b;
    b.nrow = B.rows();
    b.ncol = B.cols();
    b.nzmax = B.size();
    b.d = B.rows();
    b.x = const_cast<double*>(B.data());
    b.z = nullptr;
    b.xtype = CHOLMOD_REAL;
    b.dtype = CHOLMOD_DOUBLE;
    cholmod_dense* x = nullptr;
    // cholmod_solve2 reuses the Y and E workspaces across calls.
    cholmod_solve2(CHOLMOD_A, L_, &b, nullptr, &x, nullptr, &Y_, &E_, &common_);
    X.resize(B.rows(), B.cols());
    std::memcpy(X.data(), x->x, sizeof(double) * B.size());
    cholmod_free_dense(&x, &common_);
  }

  int analyses() const override { return analyses_; }

 private:
  bool analyze() {
    if (L_) cholmod_free_factor(&L_, &common_);
    L_ = cholmod_analyze(A_, &common_);
    ++analyses_;
    return L_ != nullptr;
  }
  bool factorize() {
    const int ok = cholmod_factorize(A_, L_, &common_);
    return ok && common_.status == CHOLMOD_OK && L_->minor == L_->n;
  }
  void release() {
    if (L_) cholmod_free_factor(&L_, &common_);
    if (A_) cholmod_free_sparse(&A_, &common_);
  }
  static bool fail(std::string* error, const char* what) {
    *error = what;
    return false;
  }

  cholmod_common common_;
  cholmod_sparse* A_ = nullptr;
  cholmod_factor* L_ = nullptr;
  cholmod_dense* Y_ = nullptr;
  cholmod_dense* E_ = nullptr;
  int analyses_ = 0;
};

}  // namespace

std::unique_ptr<SymmetricSolver> make_cholmod_solver() {
  return std::make_unique<CholmodSolver>();
}

}  // namespace lfdem::detail
