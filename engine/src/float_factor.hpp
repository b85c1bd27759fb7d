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
#include <new>
#include <utility>
#include <vector>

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
  // False if L is not a supernodal LL^T factor (then the caller keeps CHOLMOD's solves).
  bool load_structure(const cholmod_factor& L);
  void load_values(const cholmod_factor& L);
  // load_values(L), returning the memory pages of L.x to the system as they are read: L's
  // values are zero or garbage afterwards, until a numeric factorisation writes them again
  // (CHOLMOD's supernodal factorisation clears each supernode before it fills it).
  void take_values(cholmod_factor& L);
  // Frees the single-precision values (ready() is then false); the structure stays.
  void release_values();
  bool ready() const { return ready_; }
  // x_c = A^-1 b_c for c < k (k = 1 or 2), columns of length n (the matrix dimension).
  void solve(int k, const double* const* b, double* const* x);

 private:
  template <int K>
  void solve_k(const double* const* b, double* const* x);

  void convert(const cholmod_factor& L, bool release_source);

  bool ready_ = false;
  int n_ = 0, nsuper_ = 0;
  std::size_t entries_ = 0;  // values of the supernodal blocks, px[nsuper]
  std::vector<int> super_, pi_, px_, s_, perm_;
  std::vector<float, Aligned64<float>> values_;
  std::vector<double, Aligned64<double>> y_[2], t_[2];  // permuted solution, gather/scatter buffers
};

}  // namespace lfdem::detail
