// CHOLMOD solver: supernodal Cholesky with the symbolic analysis kept while the pattern holds,
// the factor and all solve workspaces kept between calls, and the lagged factorisation with
// preconditioned conjugate gradients described in solver.hpp.
//
// Memory (the factor is most of a run's: at N = 8000 its double values are 320 MB, the
// single-precision copy 160 MB, CHOLMOD's update workspace during a factorisation 62 MB): CHOLMOD
// reads the matrix through a view of SymBlockMatrix's arrays, not a copy; the double values are
// needed only by the direct solves right after a factorisation, so the single-precision copy
// is made when the factor starts to lag, taking over L's pages as it goes (FloatFactor::
// take_values), and is freed again before the next analysis or factorisation. At no time do the
// double factor, its single-precision copy and the factorisation's workspace all occupy memory.
#include <cholmod.h>
#include <dlfcn.h>

#include <chrono>
#include <algorithm>
#include <cstring>
#include <mutex>
#include <vector>

#include "block_rescaling.hpp"
#include "float_factor.hpp"
#include "lfdem/process_memory.hpp"
#include "solver.hpp"
#include "thread_team.hpp"

namespace lfdem::detail {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// A cholmod_dense view of column-major memory (no ownership, no copy).
cholmod_dense dense_view(double* data, size_t rows, size_t cols) {
  cholmod_dense d;
  d.nrow = rows;
  d.ncol = cols;
  d.nzmax = rows * cols;
  d.d = rows;
  d.x = data;
  d.z = nullptr;
  d.xtype = CHOLMOD_REAL;
  d.dtype = CHOLMOD_DOUBLE;
  return d;
}

class CholmodSolver final : public SymmetricSolver {
 public:
  CholmodSolver(const SolverParams& params, ThreadTeam* team) : params_(params), team_(team) {
    cholmod_start(&common_);
    common_.print = 0;  // the engine never prints; failures come back as errors
    // METIS nested dissection alone. CHOLMOD's default tries AMD first and METIS only when AMD's
    // factor is dense enough, then keeps the sparser: for these matrices METIS wins at every N
    // measured (N = 500: 12 % fewer factor entries and a third fewer flops than the AMD factor
    // the default keeps there; N = 1000, 2000: the default ends at METIS after paying for AMD
    // too, twice the analysis time). engine/README.md has the figures.
    common_.nmethods = 1;
    common_.method[0].ordering = CHOLMOD_METIS;
    common_.postorder = 1;
  }
  ~CholmodSolver() override {
    if (L_) cholmod_free_factor(&L_, &common_);
    if (work_.X) cholmod_free_dense(&work_.X, &common_);
    if (work_.Y) cholmod_free_dense(&work_.Y, &common_);
    if (work_.E) cholmod_free_dense(&work_.E, &common_);
    cholmod_finish(&common_);
  }

  bool factor(const SymBlockMatrix& m, bool pattern_changed, std::string* error) override {
    const auto t0 = Clock::now();
    m_ = &m;
    const size_t n = m.dimension();
    if (pattern_changed || !L_ || L_->n != n || m.row_indices().size() != pattern_entries_)
      pattern_pending_ = true;
    pattern_entries_ = m.row_indices().size();
    bool ok = true;
    if (!L_ || L_->n != n || !params_.lagged_factor || stale_ ||
        (pattern_pending_ && !params_.lag_pattern_changes)) {
      ok = refactor(error);
    } else {
      lagging_ = true;  // keep the factor of an earlier matrix as the preconditioner
      // From here on only CG's preconditioner reads the factor: in single precision if it can.
      if (float_structure_ok_ && !float_.ready()) {
        float_.take_values(*L_);
        double_values_ = false;
        if (params_.half_preconditioner) float_.compress(float_.half_min_bytes(), team_);
      }
    }
    counters_.factor_seconds += seconds_since(t0);
    return ok;
  }

  bool solve(const Eigen::MatrixXd& B, Eigen::MatrixXd& X, std::string* error) override {
    const auto t0 = Clock::now();
    ++counters_.solves;
    bool ok = true;
    if (!lagging_) {
      direct(B, X);
      account(1, false, B.cols());
    } else if (int it = 0; pcg(B, X, &it)) {
      if (it > params_.refactor_iterations) stale_ = true;
      account(it, true, B.cols());
    } else {
      const auto t1 = Clock::now();
      ok = refactor(error, /*allow_float=*/false);  // the direct solve needs the double factor
      counters_.factor_seconds += seconds_since(t1);
      if (ok) direct(B, X);
    }
    if (ok) remember(X);
    counters_.solve_seconds += seconds_since(t0);
    return ok;
  }

  void reset() override {
    stale_ = true;
    for (History& h : history_) h.count = 0;
  }

 private:
  // Single-column solve workspaces; cholmod_solve2 reuses X, Y and E while their shapes hold.
  struct Work {
    cholmod_dense* X = nullptr;
    cholmod_dense* Y = nullptr;
    cholmod_dense* E = nullptr;
  };

  // Points A_ at the arrays of *m_ (lower triangle, sorted, packed; stype -1). CHOLMOD reads A
  // in analysis and factorisation only, both called with *m_ as it stands.
  void view_matrix() {
    const size_t n = m_->dimension();
    A_.nrow = n;
    A_.ncol = n;
    A_.nzmax = m_->row_indices().size();
    A_.p = const_cast<int*>(m_->column_pointers().data());
    A_.i = const_cast<int*>(m_->row_indices().data());
    A_.nz = nullptr;
    A_.x = const_cast<double*>(m_->values().data());
    A_.z = nullptr;
    A_.stype = -1;
    A_.itype = CHOLMOD_INT;
    A_.xtype = CHOLMOD_REAL;
    A_.dtype = CHOLMOD_DOUBLE;
    A_.sorted = 1;
    A_.packed = 1;
  }

  bool load_pattern(std::string* error) {
    view_matrix();
    if (!analyze()) return fail(error, "cholmod_analyze failed");
    return true;
  }

  // Numeric factorisation of the current matrix: in single precision into float_ where it can
  // (SolverParams::float_factorisation; the solves are then CG from the first on), else with
  // CHOLMOD in double, in place in L_, and the next solve is direct.
  bool refactor(std::string* error, bool allow_float = true) {
    if (pattern_pending_) {
      if (!load_pattern(error)) return false;
      pattern_pending_ = false;
    }
    view_matrix();
    if (params_.rescale_blocks && params_.lagged_factor) rescaling_.set_factorised(*m_, team_);
    lagging_ = false;
    stale_ = false;
    age_.solves = 0;
    age_.iterations = 0;
    age_.last_cg = -1;
    ++counters_.factorisations;
    if (allow_float && factorize_in_single_precision()) {
      lagging_ = true;
      return true;
    }
    if (factorize()) return true;
    // Retry once with a simplicial factorisation, as the reference does.
    common_.supernodal = CHOLMOD_SIMPLICIAL;
    const bool ok = analyze() && factorize();
    common_.supernodal = CHOLMOD_AUTO;
    if (!ok) return fail(error, "CHOLMOD factorisation failed: resistance matrix not positive definite");
    // The next pattern change returns to the supernodal analysis.
    return true;
  }

  // x = (L L^T)^-1 b with the current factor (and its permutation), for one column. One column
  // at a time on purpose: CHOLMOD then runs its supernodal solves with BLAS-2 (dtrsv, dgemv),
  // while for two or more columns it calls dgemm, whose panel packing cost more than the
  // arithmetic here (perf: about 30 % of the run in dgemm_incopy/itcopy at N = 1000).
  void apply_factor(const double* b, double* x) {
    cholmod_dense bv = dense_view(const_cast<double*>(b), m_->dimension(), 1);
    cholmod_solve2(CHOLMOD_A, L_, &bv, nullptr, &work_.X, nullptr, &work_.Y, &work_.E, &common_);
    std::memcpy(x, work_.X->x, sizeof(double) * m_->dimension());
  }

  void direct(const Eigen::MatrixXd& B, Eigen::MatrixXd& X) {
    X.resize(B.rows(), B.cols());
    for (Eigen::Index c = 0; c < B.cols(); ++c) apply_factor(B.col(c).data(), X.col(c).data());
  }

  // Conjugate gradients on the current matrix, preconditioned by the lagged factor, all columns
  // at once (one factor solve per iteration for the columns not yet converged). Returns false if
  // some column has not converged after max_cg_iterations.
  bool pcg(const Eigen::MatrixXd& B, Eigen::MatrixXd& X, int* iterations) {
    const Eigen::Index n = B.rows(), k = B.cols();
    initial_guess(n, k, X);
    R_ = B;
    Z_.setZero(n, k);
    Q_.resize(n, k);
    bnorm_.resize(k);
    rz_.resize(k);
    active_.clear();
    for (Eigen::Index c = 0; c < k; ++c) {
      bnorm_[c] = B.col(c).norm();
      if (!(bnorm_[c] > 0)) X.col(c).setZero();
    }
    multiply(X.data(), Q_.data(), static_cast<int>(k));
    for (Eigen::Index c = 0; c < k; ++c) {
      if (!(bnorm_[c] > 0)) continue;
      R_.col(c) -= Q_.col(c);
      if (R_.col(c).norm() > params_.cg_tolerance * bnorm_[c]) active_.push_back(static_cast<int>(c));
    }
    if (active_.empty()) {
      *iterations = 0;
      return true;
    }
    if (params_.rescale_blocks) rescaling_.set_current(*m_, team_);
    precondition();
    P_ = Z_;
    for (int c : active_) rz_[c] = R_.col(c).dot(Z_.col(c));
    for (int it = 1; it <= params_.max_cg_iterations; ++it) {
      ++counters_.cg_iterations;
      size_t kept = 0;
      // One pass over the matrix for every column (converged ones ride along unused).
      multiply(P_.data(), Q_.data(), static_cast<int>(k));
      for (int c : active_) {
        const double alpha = rz_[c] / P_.col(c).dot(Q_.col(c));
        X.col(c) += alpha * P_.col(c);
        R_.col(c) -= alpha * Q_.col(c);
        const double tol = params_.cg_tolerance * bnorm_[c];
        bool done = false;
        if (R_.col(c).norm() <= tol) {
          // The recurrence drifts from the true residual; accept on the true one only.
          multiply(X.col(c).data(), Q_.col(c).data(), 1);
          R_.col(c) = B.col(c) - Q_.col(c);
          done = R_.col(c).norm() <= tol;
        }
        if (!done) active_[kept++] = c;
      }
      active_.resize(kept);
      if (active_.empty()) {
        *iterations = it;
        return true;
      }
      precondition();
      for (int c : active_) {
        const double rz = R_.col(c).dot(Z_.col(c));
        P_.col(c) = Z_.col(c) + (rz / rz_[c]) * P_.col(c);
        rz_[c] = rz;
      }
    }
    return false;
  }

  // The cost rule of SolverParams::factor_speed_ratio, after a solve that cost `iterations`
  // (each over k columns; a direct solve after a factorisation counts as one). The decision is
  // taken after CG solves only, on the mean of the last two of them, since predictor and
  // corrector solves alternate between a poorer and a better starting point.
  void account(int iterations, bool cg, Eigen::Index k) {
    ++age_.solves;
    age_.iterations += iterations;
    if (!cg) return;
    const double latest = age_.last_cg < 0 ? iterations : 0.5 * (iterations + age_.last_cg);
    age_.last_cg = iterations;
    if (params_.factor_speed_ratio <= 0 || age_.factor_flops <= 0) return;
    const double iteration_flops =
        static_cast<double>(k) * 4.0 * (age_.factor_entries + static_cast<double>(pattern_entries_));
    const double factor_cost = age_.factor_flops / (params_.factor_speed_ratio * iteration_flops);
    if (latest * static_cast<double>(age_.solves) >= factor_cost + static_cast<double>(age_.iterations))
      stale_ = true;
  }

  void remember(const Eigen::MatrixXd& X) {
    if (X.cols() < 1 || X.cols() > 4) return;
    History& h = history_[X.cols()];
    if (h.count > 0 && h.x[0].rows() != X.rows()) h.count = 0;
    std::swap(h.x[2], h.x[1]);
    std::swap(h.x[1], h.x[0]);
    h.x[0] = X;
    h.count = std::min(h.count + 1, 3);
  }

  // CG's starting point: X_{k-1} + (X_{k-2} - X_{k-3}) from the last three solutions of the same
  // width. In the predictor-corrector loop the solves alternate between two configurations a
  // step apart, so the difference of the two before carries one step's change (spec §7.2:
  // predictor at x(t), corrector at the predicted x(t + dt)). With fewer, the last one.
  void initial_guess(Eigen::Index n, Eigen::Index k, Eigen::MatrixXd& X) const {
    const History* h = k >= 1 && k <= 4 ? &history_[k] : nullptr;
    if (!h || h->count == 0 || h->x[0].rows() != n) X.setZero(n, k);
    else if (h->count < 3 || !params_.extrapolate_guess) X = h->x[0];
    else X = h->x[0] + (h->x[1] - h->x[2]);
  }

  // Z = M^-1 R for the active columns: with the single-precision copy two columns a pass, else
  // with CHOLMOD's double factor one column at a time; between T and T^T where the factor is
  // rescaled (SolverParams::rescale_blocks): Z = T R first, then the factor's solve in place
  // (both solves copy their right-hand side before they write the solution).
  void precondition() {
    const int na = static_cast<int>(active_.size());
    in_.clear();
    out_.clear();
    for (int c : active_) {
      in_.push_back(R_.col(c).data());
      out_.push_back(Z_.col(c).data());
    }
    const bool rescale = rescaling_.ready();
    if (rescale) {
      rescaling_.apply(na, in_.data(), out_.data(), team_);
      in_.assign(out_.begin(), out_.end());
    }
    if (!float_.ready()) {
      for (int a = 0; a < na; ++a) apply_factor(in_[a], out_[a]);
    } else {
      for (int a = 0; a < na; a += 2)
        float_.solve(na - a >= 2 ? 2 : 1, in_.data() + a, out_.data() + a, team_);
    }
    if (rescale) rescaling_.apply_transpose(na, out_.data(), team_);
  }

  // CG's products: the split product, so that the result is the same for every thread count.
  void multiply(const double* x, double* y, int k) {
    m_->multiply(x, y, k, team_, product_work_);
  }

  bool analyze() {
    if (L_) cholmod_free_factor(&L_, &common_);
    float_.release_values();  // not to sit beside METIS's and then the new factor's memory
    {
      // METIS (through CHOLMOD) keeps its random generator in process-wide state: simulations
      // analysing at the same time in one daemon got orderings, and so results at rounding
      // level, that depended on the timing (the kill -9 soak saw 1e-10 differences between two
      // identical runs). Serialised, every analysis of a pattern gives the same ordering.
      static std::mutex metis;
      const std::lock_guard<std::mutex> lock(metis);
      L_ = cholmod_analyze(&A_, &common_);
    }
    ++counters_.analyses;
    float_structure_stale_ = true;
    float_structure_ok_ = false;
    age_.factor_flops = common_.fl;  // of the ordering cholmod_analyze chose
    age_.factor_entries = common_.lnz;
    return L_ != nullptr;
  }
  // The single-precision factorisation on the analysis's supernodes (FloatFactor::factorize);
  // false when it does not apply (a simplicial analysis, options off) or a pivot failed in
  // single precision, and the caller factorises with CHOLMOD.
  bool factorize_in_single_precision() {
    if (!params_.float_factorisation || !params_.lagged_factor || !params_.float_preconditioner)
      return false;
    if (float_structure_stale_) float_structure_ok_ = float_.load_structure(*L_);
    float_structure_stale_ = false;
    if (!float_structure_ok_) return false;
    double_values_ = false;
    if (float_.factorize(A_, team_)) {
      if (params_.half_preconditioner) float_.compress(float_.half_min_bytes(), team_);
      return true;
    }
    ++counters_.float_pivot_failures;
    return false;
  }
  bool factorize() {
    float_.release_values();  // the copy of the old factor: made again when this one lags
    // The update workspace of maxcsize doubles stays on 4 KiB pages (lfdem/process_memory.hpp).
    const NoHugePagesForSize workspace(L_->is_super ? L_->maxcsize * sizeof(double) : 0);
    const int ok = cholmod_factorize(&A_, L_, &common_) && common_.status == CHOLMOD_OK &&
                   L_->minor == L_->n;
    double_values_ = ok;
    if (ok && params_.float_preconditioner) {
      // The structure is that of the analysis; it is copied after its first factorisation.
      if (float_structure_stale_) float_structure_ok_ = float_.load_structure(*L_);
      float_structure_stale_ = false;
    }
    return ok;
  }
  static bool fail(std::string* error, const char* what) {
    *error = what;
    return false;
  }

  const SolverParams params_;
  ThreadTeam* team_;  // the team of the passes and products, null for one thread
  std::vector<double> product_work_;  // the split product's second half
  cholmod_common common_;
  cholmod_sparse A_{};  // a view of *m_ (view_matrix), as of the last analysis or factorisation
  cholmod_factor* L_ = nullptr;
  bool double_values_ = false;  // L_->x holds the factor (else its pages went to float_)
  Work work_;
  FloatFactor float_;  // single-precision copy of L_ for the preconditioner
  BlockRescaling rescaling_;  // of the factorised matrix's diagonal blocks, and T for *m_
  // precondition()'s right-hand sides and solutions, one per active column.
  std::vector<const double*> in_;
  std::vector<double*> out_;
  bool float_structure_stale_ = true, float_structure_ok_ = false;
  const SymBlockMatrix* m_ = nullptr;  // the matrix of the coming solves
  size_t pattern_entries_ = 0;         // stored entries of *m_
  // *m_'s pattern differs from that of L_'s analysis: the next refactor() analyses it first.
  bool pattern_pending_ = true;
  bool lagging_ = false;  // L_ factors an earlier matrix than *m_
  bool stale_ = false;    // the next factor() refactors
  // The current factor's cost (from the analysis) and the work of the solves since it was made.
  struct Age {
    double factor_flops = 0, factor_entries = 0;
    long solves = 0, iterations = 0;
    int last_cg = -1;  // iterations of the previous CG solve, -1 before the first
  } age_;
  // CG workspaces, kept between solves.
  Eigen::MatrixXd R_, Z_, P_, Q_;
  // The last solutions of each width (1..4 columns; the step loop alternates predictor and
  // corrector solves of 2 columns, the samples solve 4), newest first.
  struct History {
    Eigen::MatrixXd x[3];
    int count = 0;
  };
  History history_[5];
  std::vector<double> bnorm_, rz_;
  std::vector<int> active_;
};

}  // namespace

void pin_blas_threads() {
  // The BLAS library is whichever the system's alternative names; only OpenBLAS has threads of
  // its own to pin. Looked up at run time so that the engine links against any BLAS.
  using Get = int (*)();
  using Set = void (*)(int);
  static std::mutex m;
  const std::lock_guard<std::mutex> lock(m);
  const auto get = reinterpret_cast<Get>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
  const auto set = reinterpret_cast<Set>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
  if (get && set && get() != 1) set(1);
}

std::unique_ptr<SymmetricSolver> make_cholmod_solver(const SolverParams& params, ThreadTeam* team) {
  pin_blas_threads();
  return std::make_unique<CholmodSolver>(params, team);
}

}  // namespace lfdem::detail
