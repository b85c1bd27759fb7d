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
  // x_c = A^-1 b_c for c < k (k = 1 or 2), columns of length n (the matrix dimension).
  void solve(int k, const double* const* b, double* const* x);

 private:
  template <int K>
  void solve_k(const double* const* b, double* const* x);

  bool ready_ = false;
  int n_ = 0, nsuper_ = 0;
  std::vector<int> super_, pi_, px_, s_, perm_;
  std::vector<float, Aligned64<float>> values_;
  std::vector<double, Aligned64<double>> y_[2], t_[2];  // permuted solution, gather/scatter buffers
};

}  // namespace lfdem::detail
