// A single-precision copy of a CHOLMOD supernodal Cholesky factor (P A P^T = L L^T) and the
// preconditioner solve x = (P^T L L^T P)^-1 b for one or two columns with it, both columns in
// one pass over L. Used only as the preconditioner of conjugate gradients, which accept a
// solution on its true residual in double precision (solver.hpp): the copy halves the bytes
// read per pass, and the two columns share each pass, so a two-column preconditioner solve
// reads L a quarter as often as two one-column double solves. Sums are in double.
//
// load_structure() after each symbolic analysis, load_values() or take_values() after each
// numeric factorisation. take_values() hands the pages of L's double values back to the system
// as it converts them, so that the double and the single-precision copy never both occupy
// memory in full (at N = 8000 they are 320 and 160 MB); release_values() frees the copy before
// the next factorisation. Owns its arrays and workspaces; not thread-safe.
#pragma once

#include <cholmod.h>

#include <cstddef>
#include <cstdint>
#include <new>
#include <utility>
#include <vector>

#include "lfdem/process_memory.hpp"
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
  // Large blocks (the single-precision factor) start on a huge page and are advised as such
  // (lfdem/process_memory.hpp).
  static std::size_t alignment(std::size_t n) { return n * sizeof(T) >= kHugePageBlock ? kHugePage : 64; }
  T* allocate(std::size_t n) {
    T* p = static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t(alignment(n))));
    advise_huge_pages(p, n * sizeof(T));
    return p;
  }
  void deallocate(T* p, std::size_t n) { ::operator delete(p, std::align_val_t(alignment(n))); }
  // resize() leaves new elements uninitialised instead of zeroing them, so that a fresh array
  // costs no resident memory until written (take_values writes it as it frees L's pages).
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... A>
  void construct(U* p, A&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<A>(args)...);
  }
  template <class U>
  bool operator==(const Aligned64<U>&) const { return true; }
  template <class U>
  bool operator!=(const Aligned64<U>&) const { return false; }
};

class FloatFactor {
 public:
  // False if L is not a supernodal LL^T factor (then the caller keeps CHOLMOD's solves). L may
  // be symbolic (the analysis alone) or numeric; only its structure is read.
  bool load_structure(const cholmod_factor& L);
  // The numeric factorisation in single precision of the matrix A (lower triangle, the pattern
  // of the analysis behind load_structure), on CHOLMOD's supernodes and permutation: P A P^T =
  // L L^T with L in this object's values, CHOLMOD's double factor never filled. Left-looking,
  // with single-precision BLAS and LAPACK for the dense blocks (float_factorize.cpp). False if a
  // pivot is not positive in single precision (the caller then factorises with CHOLMOD in
  // double), or if A's pattern is not within L's. Deterministic: the same A, the same values,
  // with or without the team (which factorises the schedule's two bins concurrently).
  bool factorize(const cholmod_sparse& A, ThreadTeam* team = nullptr);
  void load_values(const cholmod_factor& L);
  // load_values(L), returning the memory pages of L.x to the system as they are read: L's
  // values are zero or garbage afterwards, until a numeric factorisation writes them again
  // (CHOLMOD's supernodal factorisation clears each supernode before it fills it).
  void take_values(cholmod_factor& L);
  // Frees the values (ready() is then false); the structure stays.
  void release_values();
  bool ready() const { return ready_; }
  // Replaces the ready single-precision values by half-precision ones for the solves: IEEE
  // binary16, each column of L divided by the power of two that puts its largest magnitude in
  // [2^(kHalfTopExponent - 1), 2^kHalfTopExponent), giving the single-precision pages back as
  // it goes. A pass then reads two bytes per entry instead of four; the passes convert the
  // values as they load them and compute in double as before. False, and nothing changed,
  // where the CPU lacks AVX2, FMA or F16C, or no values are ready, or the single-precision
  // values take less than min_bytes.
  // The team converts two halves of the supernodes concurrently (the same values either way).
  bool compress(std::size_t min_bytes = 0, ThreadTeam* team = nullptr);
  // Where compression pays (the min_bytes the solver passes): with the AVX2 kernels, from 16
  // MiB of single-precision values on (N ~ 1500). Below that a pass runs from the cache and
  // the halved bytes did not pay for the precision lost (N = 1000, 8 MiB: 11 % more CG
  // iterations and a 7 % slower step; N = 2000, 23 MiB: 10 % faster). With the AVX-512 kernels
  // a half-precision pass takes fewer instructions than a single-precision one, cache or not,
  // so always (lfdem_bench, ms per step, single against half: N = 200 1.88 -> 1.83, 500 6.6 ->
  // 6.3, 1000 15.6 -> 13.9).
  static constexpr std::size_t kHalfMinBytes = std::size_t(16) << 20;
  static constexpr std::size_t kWideHalfMinBytes = 0;
  std::size_t half_min_bytes() const { return wide_half_ ? kWideHalfMinBytes : kHalfMinBytes; }
  bool compressed() const { return compressed_; }
  // The compressed factor's passes in AVX-512 lanes where the CPU has them (the default), else
  // in AVX2 lanes; the two differ in the last bits of a column's sums (float_factor.cpp). The
  // setter is for tests, which compare the two.
  static bool wide_half_kernels_supported();
  void set_wide_half_kernels(bool on) { wide_half_ = on && wide_half_kernels_supported(); }
  bool wide_half_kernels() const { return wide_half_; }
  static constexpr int kHalfTopExponent = 15;  // binary16 holds up to 65504 < 2^16
  // x_c = A^-1 b_c for c < k (k = 1 or 2), columns of length n (the matrix dimension); x_c may
  // be b_c (b is read whole before x is written). The bins' parts run on the team's members
  // when team is given; the result is the same with or without it, for any team size.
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
  // Top supernodes that factorize() takes in two parts (for tests).
  int wide_top_supernodes() const;

 private:
  // Splits the elimination tree of the supernodes into a serial top (the separators near the
  // root) and two bins of disjoint subtrees of about equal work (entries of L), which the
  // forward and backward passes treat concurrently: backward, the bins read only rows already
  // final; forward, their updates of top rows go to one accumulator per bin, added to y in bin
  // order before the top is solved. The schedule depends on the structure alone.
  void schedule(const int* super, const int* pi, const int* s);

  void convert(const cholmod_factor& L, bool release_source);
  void compress_range(int first, int last);  // supernodes [first, last) of compress()
  void release_half();  // not compressed any more; the half-precision pages go back
  void size_values();
  // Where each stored entry of A goes in values_ (factorize), made for the pattern of A at the
  // first factorisation after load_structure; supernode of each column; a factorisation's
  // workspaces (descendant lists, relative rows, the update block).
  bool map_matrix(const cholmod_sparse& A);
  bool factor_supernode(int sn, int ws, int* top_head);
  bool factor_wide_supernode(int sn, ThreadTeam* team);
  bool wide_supernode(int sn) const;
  int rows_before(int d, int p, int k2) const;
  void apply_update(int sn, int d, int p, int q, int r0, int r1, const int* rel, std::vector<float>& update);
  void move_on(int d, int q, int* top_head);
  // A top supernode with at least this many entries is factorised in two parts by rows
  // (factor_wide_supernode), in panels of kPanelColumns columns; both from the structure alone.
  static constexpr long kWideFactorEntries = 256 * 256;
  static constexpr int kPanelColumns = 192;
  struct PendingUpdate {
    int d, p, q;
  };
  std::vector<PendingUpdate> pending_;
  std::vector<std::uint32_t> a_map_;
  std::size_t a_map_nnz_ = 0;
  bool a_map_ok_ = false;
  std::vector<int> col_super_, head_, bin_head_[kBins], next_, lpos_, rel_[kBins];
  std::vector<char> in_top_;
  std::vector<float> update_[kBins];

  bool ready_ = false;
  int n_ = 0, nsuper_ = 0;
  std::size_t entries_ = 0;  // values of the supernodal blocks, px[nsuper]
  std::vector<int> super_, pi_, px_, s_, perm_;
  std::vector<int> split_;  // per supernode: rows below it in its own subtree (see schedule())
  std::vector<Range> bins_[kBins], top_;  // supernode ranges, ascending
  std::vector<Range> top_cols_;           // the top's column ranges
  std::vector<float, Aligned64<float>> values_;
  // compress(): the half-precision values (in values_'s layout) and each column's scale.
  bool compressed_ = false;
  bool wide_half_ = wide_half_kernels_supported();
  std::vector<std::uint16_t, Aligned64<std::uint16_t>> half_;
  std::vector<float> scale_;
  // Permuted solution; per bin, gather/scatter buffers and accumulators of top-row updates.
  std::vector<double, Aligned64<double>> y_[2], t_[kBins][2], acc_[kBins][2];
  // Per column of the widest supernode: a wide diagonal block's sums below the chunk, and within.
  std::vector<double, Aligned64<double>> sums_[2], inner_[2];
  double* sums_inner_[2] = {nullptr, nullptr};
};

}  // namespace lfdem::detail
