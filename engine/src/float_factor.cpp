// Supernodal triangular solves with a single-precision factor (see float_factor.hpp).
//
// CHOLMOD's supernodal layout: supernode s holds columns super[s] .. super[s+1]-1 of L, its row
// indices are s[pi[s] .. pi[s+1]) (the first ncol of them are those columns themselves) and its
// values are a column-major nrow x ncol block at x[px[s]]. The passes below walk the supernodes
// once each way; the rows below the diagonal block go through a contiguous buffer so that the
// inner loops stream one column of L for both right-hand sides.
#include "float_factor.hpp"

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>

namespace lfdem::detail {
namespace {

// The kernels, compiled for AVX-512 and AVX2 machines besides the baseline (picked at load).
#define LFDEM_KERNEL __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))

struct Layout {
  const int* super;
  const int* pi;
  const int* px;
  const int* s;
  const float* x;
  int nsuper;
};

// Both kernels take the columns of a supernode four at a time so that each value of the
// buffers is loaded and stored once per four columns of L; K (1 or 2) right-hand sides share
// every load of L.
template <int K>
inline __attribute__((always_inline)) void forward(const Layout& L, double* const* y,
                                                   double* const* t) {
  double* y0 = y[0];
  double* y1 = y[K - 1];
  double* t0 = t[0];
  double* t1 = t[K - 1];
  for (int sn = 0; sn < L.nsuper; ++sn) {
    const int k1 = L.super[sn], ncol = L.super[sn + 1] - k1;
    const int psi = L.pi[sn], nrow = L.pi[sn + 1] - psi, m = nrow - ncol;
    const float* block = L.x + L.px[sn];
    // Diagonal block: y[k1 ..] = L_dd^-1 y[k1 ..], column by column.
    for (int c = 0; c < ncol; ++c) {
      const float* col = block + static_cast<long>(c) * nrow;
      const double v0 = y0[k1 + c] /= col[c];
      const double v1 = K == 2 ? (y1[k1 + c] /= col[c]) : 0.0;
#pragma omp simd
      for (int r = c + 1; r < ncol; ++r) {
        const double l = col[r];
        y0[k1 + r] -= l * v0;
        if constexpr (K == 2) y1[k1 + r] -= l * v1;
      }
    }
    if (m == 0) continue;
    // Rows below: t = L_od y[k1 ..], then scattered into y.
    std::fill(t0, t0 + m, 0.0);
    if constexpr (K == 2) std::fill(t1, t1 + m, 0.0);
    const float* od = block + ncol;
    int c = 0;
    for (; c + 4 <= ncol; c += 4) {
      const float* a = od + static_cast<long>(c) * nrow;
      const float* b = a + nrow;
      const float* d = b + nrow;
      const float* e = d + nrow;
      const double u0 = y0[k1 + c], u1 = y0[k1 + c + 1], u2 = y0[k1 + c + 2], u3 = y0[k1 + c + 3];
      const double w0 = y1[k1 + c], w1 = y1[k1 + c + 1], w2 = y1[k1 + c + 2], w3 = y1[k1 + c + 3];
#pragma omp simd
      for (int r = 0; r < m; ++r) {
        const double la = a[r], lb = b[r], ld = d[r], le = e[r];
        t0[r] += la * u0 + lb * u1 + ld * u2 + le * u3;
        if constexpr (K == 2) t1[r] += la * w0 + lb * w1 + ld * w2 + le * w3;
      }
    }
    for (; c < ncol; ++c) {
      const float* a = od + static_cast<long>(c) * nrow;
      const double u = y0[k1 + c], w = y1[k1 + c];
#pragma omp simd
      for (int r = 0; r < m; ++r) {
        const double la = a[r];
        t0[r] += la * u;
        if constexpr (K == 2) t1[r] += la * w;
      }
    }
    const int* rows = L.s + psi + ncol;
    for (int r = 0; r < m; ++r) {
      y0[rows[r]] -= t0[r];
      if constexpr (K == 2) y1[rows[r]] -= t1[r];
    }
  }
}

template <int K>
inline __attribute__((always_inline)) void backward(const Layout& L, double* const* y,
                                                    double* const* t) {
  double* y0 = y[0];
  double* y1 = y[K - 1];
  double* t0 = t[0];
  double* t1 = t[K - 1];
  for (int sn = L.nsuper - 1; sn >= 0; --sn) {
    const int k1 = L.super[sn], ncol = L.super[sn + 1] - k1;
    const int psi = L.pi[sn], nrow = L.pi[sn + 1] - psi, m = nrow - ncol;
    const float* block = L.x + L.px[sn];
    if (m > 0) {
      // y[k1 ..] -= L_od^T y[rows below], with those rows gathered first.
      const int* rows = L.s + psi + ncol;
      for (int r = 0; r < m; ++r) {
        t0[r] = y0[rows[r]];
        if constexpr (K == 2) t1[r] = y1[rows[r]];
      }
      const float* od = block + ncol;
      int c = 0;
      for (; c + 4 <= ncol; c += 4) {
        const float* a = od + static_cast<long>(c) * nrow;
        const float* b = a + nrow;
        const float* d = b + nrow;
        const float* e = d + nrow;
        double s0 = 0, s1 = 0, s2 = 0, s3 = 0, z0 = 0, z1 = 0, z2 = 0, z3 = 0;
#pragma omp simd reduction(+ : s0, s1, s2, s3, z0, z1, z2, z3)
        for (int r = 0; r < m; ++r) {
          const double p = t0[r], q = t1[r];
          s0 += a[r] * p;
          s1 += b[r] * p;
          s2 += d[r] * p;
          s3 += e[r] * p;
          if constexpr (K == 2) {
            z0 += a[r] * q;
            z1 += b[r] * q;
            z2 += d[r] * q;
            z3 += e[r] * q;
          }
        }
        y0[k1 + c] -= s0;
        y0[k1 + c + 1] -= s1;
        y0[k1 + c + 2] -= s2;
        y0[k1 + c + 3] -= s3;
        if constexpr (K == 2) {
          y1[k1 + c] -= z0;
          y1[k1 + c + 1] -= z1;
          y1[k1 + c + 2] -= z2;
          y1[k1 + c + 3] -= z3;
        }
      }
      for (; c < ncol; ++c) {
        const float* a = od + static_cast<long>(c) * nrow;
        double s0 = 0, z0 = 0;
#pragma omp simd reduction(+ : s0, z0)
        for (int r = 0; r < m; ++r) {
          s0 += a[r] * t0[r];
          if constexpr (K == 2) z0 += a[r] * t1[r];
        }
        y0[k1 + c] -= s0;
        if constexpr (K == 2) y1[k1 + c] -= z0;
      }
    }
    // Diagonal block: y[k1 ..] = L_dd^-T y[k1 ..], last column first.
    for (int c = ncol - 1; c >= 0; --c) {
      const float* col = block + static_cast<long>(c) * nrow;
      double s0 = 0, z0 = 0;
#pragma omp simd reduction(+ : s0, z0)
      for (int r = c + 1; r < ncol; ++r) {
        const double l = col[r];
        s0 += l * y0[k1 + r];
        if constexpr (K == 2) z0 += l * y1[k1 + r];
      }
      y0[k1 + c] = (y0[k1 + c] - s0) / col[c];
      if constexpr (K == 2) y1[k1 + c] = (y1[k1 + c] - z0) / col[c];
    }
  }
}

LFDEM_KERNEL void passes_1(const Layout& L, double* const* y, double* const* t) {
  forward<1>(L, y, t);
  backward<1>(L, y, t);
}
LFDEM_KERNEL void passes_2(const Layout& L, double* const* y, double* const* t) {
  forward<2>(L, y, t);
  backward<2>(L, y, t);
}

}  // namespace

bool FloatFactor::load_structure(const cholmod_factor& L) {
  ready_ = false;
  if (!L.is_super || !L.is_ll || L.xtype != CHOLMOD_REAL || L.itype != CHOLMOD_INT) return false;
  n_ = static_cast<int>(L.n);
  nsuper_ = static_cast<int>(L.nsuper);
  const int* super = static_cast<const int*>(L.super);
  const int* pi = static_cast<const int*>(L.pi);
  const int* px = static_cast<const int*>(L.px);
  super_.assign(super, super + nsuper_ + 1);
  pi_.assign(pi, pi + nsuper_ + 1);
  px_.assign(px, px + nsuper_ + 1);
  s_.assign(static_cast<const int*>(L.s), static_cast<const int*>(L.s) + pi_[nsuper_]);
  perm_.assign(static_cast<const int*>(L.Perm), static_cast<const int*>(L.Perm) + n_);
  int widest = 0;
  for (int sn = 0; sn < nsuper_; ++sn)
    widest = std::max(widest, (pi_[sn + 1] - pi_[sn]) - (super_[sn + 1] - super_[sn]));
  for (int q = 0; q < 2; ++q) {
    y_[q].assign(n_, 0.0);
    t_[q].assign(std::max(widest, 1), 0.0);
  }
  entries_ = static_cast<size_t>(px_[nsuper_]);
  release_values();
  return true;
}

void FloatFactor::load_values(const cholmod_factor& L) { convert(L, false); }

void FloatFactor::take_values(cholmod_factor& L) { convert(L, true); }

void FloatFactor::release_values() {
  ready_ = false;
  decltype(values_)().swap(values_);
}

// The copy goes in slices of 2 MiB of doubles; after each, the whole pages of L.x read so far
// are dropped (madvise MADV_DONTNEED: private anonymous memory, which malloc's is, reads as
// zeros afterwards and costs no resident memory until written). The values copied are the
// same either way, so results do not depend on release_source.
void FloatFactor::convert(const cholmod_factor& L, bool release_source) {
  ready_ = false;
  if (values_.size() != entries_) {
    release_values();
    values_.resize(entries_);
  }
  const double* x = static_cast<const double*>(L.x);
  const std::uintptr_t page = static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE));
  const std::uintptr_t start = reinterpret_cast<std::uintptr_t>(x);
  std::uintptr_t dropped = (start + page - 1) / page * page;  // first page not yet dropped
  constexpr size_t kSlice = size_t(1) << 18;
  for (size_t k0 = 0; k0 < entries_; k0 += kSlice) {
    const size_t k1 = std::min(entries_, k0 + kSlice);
    for (size_t k = k0; k < k1; ++k) values_[k] = static_cast<float>(x[k]);
    if (!release_source || page == 0) continue;
    const std::uintptr_t read_end = reinterpret_cast<std::uintptr_t>(x + k1) / page * page;
    if (read_end > dropped) {
      // Advice only: if the kernel refuses, the pages simply stay resident.
      madvise(reinterpret_cast<void*>(dropped), read_end - dropped, MADV_DONTNEED);
      dropped = read_end;
    }
  }
  ready_ = true;
}

void FloatFactor::solve(int k, const double* const* b, double* const* x) {
  // y = P b, solve L L^T z = y, x = P^T z (CHOLMOD: row i of L L^T is row Perm[i] of A).
  for (int q = 0; q < k; ++q)
    for (int i = 0; i < n_; ++i) y_[q][i] = b[q][perm_[i]];
  const Layout layout{super_.data(), pi_.data(), px_.data(), s_.data(), values_.data(), nsuper_};
  double* y[2] = {y_[0].data(), y_[1].data()};
  double* t[2] = {t_[0].data(), t_[1].data()};
  if (k == 2) passes_2(layout, y, t);
  else passes_1(layout, y, t);
  for (int q = 0; q < k; ++q)
    for (int i = 0; i < n_; ++i) x[q][perm_[i]] = y_[q][i];
}

}  // namespace lfdem::detail
