// A single-precision copy of a CHOLMOD supernodal Cholesky factor (P A P^T = L L^T) and the
// preconditioner solve x = (P^T L L^T P)^-1 b for one or two columns with it, both columns in
// one pass over L. Used only as the preconditioner of conjugate gradients, which accept a
// solution on its true residual in double precision (solver.hpp): the copy halves the bytes
// read per pass, and the two columns share each pass, so a two-column preconditioner solve
// reads L a quarter as often as two one-column double solves. Sums are in double.
//
// load_structure() after each symbolic analysis, load_values() after each numeric
// factorisation. Owns its arrays and workspaces; not thread-safe.
#pragma once

#include <cholmod.h>

#include <cstddef>
#include <new>
#include <utility>
#include <vector>

#include "thread_team.hpp"

namespace lfdem::detail {

// Allocates on 64-byte boundaries. Vectorised sums may peel iterations up to an aligned
// address; with malloc's 16-byte alignment their order, and the last bits of the result, could
// then depend on where the heap put the arrays, and a run would not reproduce itself exactly.
template <class T>
struct Aligned64 {
  using value_type = T;
  Aligned64() = default;
  template <class U>
  Aligned64(const Aligned64<U>&) {}
  T* allocate(std::size_t n) {
    return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t(64)));
  }
  void deallocate(T* p, std::size_t) { ::operator delete(p, std::align_val_t(64)); }
  template <class U>
  bool operator==(const Aligned64<U>&) const { return true; }
  template <class U>
  bool operator!=(const Aligned64<U>&) const { return false; }
};

class FloatFactor {
 public:
  // False if L is not a supernodal LL^T factor (then the caller keeps CHOLMOD's solves).
  bool load_structure(const cholmod_factor& L);
  void load_values(const cholmod_factor& L);
  bool ready() const { return ready_; }
  // x_c = A^-1 b_c for c < k (k = 1 or 2), columns of length n (the matrix dimension). The
  // bins' parts run on the team's members when team is given; the result is the same with or
  // without it, for any team size.
  void solve(int k, const double* const* b, double* const* x, ThreadTeam* team = nullptr);

  // The schedule's two bins of independent subtrees (for tests): supernode ranges.
  static constexpr int kBins = 2;
  // A top supernode with at least this many entries below its diagonal block is shared between
  // two threads (when there are two).
  static constexpr long kWideEntries = 16384;
  // A top supernode's diagonal block with at least kWideColumns columns is solved in chunks of
  // kChunkColumns columns, shared between two threads (when there are two); backward, the chunks
  // are used with one thread too, so that the sums are split the same way.
  static constexpr int kWideColumns = 384, kChunkColumns = 128;
  using Range = std::pair<int, int>;
  const std::vector<Range>& bin(int b) const { return bins_[b]; }
  const std::vector<Range>& top() const { return top_; }

 private:
  // Splits the elimination tree of the supernodes into a serial top (the separators near the
  // root) and two bins of disjoint subtrees of about equal work (entries of L), which the
  // forward and backward passes treat concurrently: backward, the bins read only rows already
  // final; forward, their updates of top rows go to one accumulator per bin, added to y in bin
  // order before the top is solved. The schedule depends on the structure alone.
  void schedule(const int* super, const int* pi, const int* s);

  bool ready_ = false;
  int n_ = 0, nsuper_ = 0;
  std::vector<int> super_, pi_, px_, s_, perm_;
  std::vector<int> split_;  // per supernode: rows below it in its own subtree (see schedule())
  std::vector<Range> bins_[kBins], top_;  // supernode ranges, ascending
  std::vector<Range> top_cols_;           // the top's column ranges
  std::vector<float, Aligned64<float>> values_;
  // Permuted solution; per bin, gather/scatter buffers and accumulators of top-row updates.
  std::vector<double, Aligned64<double>> y_[2], t_[kBins][2], acc_[kBins][2];
  // Per column of the widest supernode: a wide diagonal block's sums below the chunk, and within.
  std::vector<double, Aligned64<double>> sums_[2], inner_[2];
  double* sums_inner_[2] = {nullptr, nullptr};
};

}  // namespace lfdem::detail
