// Supernodal triangular solves with a single-precision factor (see float_factor.hpp).
//
// CHOLMOD's supernodal layout: supernode s holds columns super[s] .. super[s+1]-1 of L, its row
// indices are s[pi[s] .. pi[s+1]) (the first ncol of them are those columns themselves) and its
// values are a column-major nrow x ncol block at x[px[s]]. The passes below walk the supernodes
// once each way; the rows below the diagonal block go through a contiguous buffer so that the
// inner loops stream one column of L for both right-hand sides.
#include "float_factor.hpp"


#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#if defined(__x86_64__)
#include <cpuid.h>
#include <immintrin.h>
#endif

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
  // Rows below the diagonal block of supernode s that lie in its own subtree of the schedule
  // (the first split[s] of them, as rows are sorted): they are updated in y, the rest, rows of
  // the serial top, in the accumulator of the subtree's bin.
  const int* split;
  // After FloatFactor::compress(): the values as IEEE binary16 bits (x unused), column k of L
  // scaled by scale[k], a power of two.
  const std::uint16_t* h = nullptr;
  const float* scale = nullptr;
  bool wide = false;  // h's passes in AVX-512 lanes (half::avx512), else in AVX2 (half::avx2)
};

// The passes over a compressed factor (FloatFactor::compress), for CPUs with AVX2, FMA and
// F16C (compress() checks): the same walk as forward() and backward() below, with the values
// converted from half precision as they are loaded, and every product in double with fused
// multiply-adds in a fixed order, the scalar tails included (std::fma), so that a row's or a
// column's sum is the same whichever range of rows holds it. The kernels (half_kernels.inc)
// are compiled twice, on eight values of L at a time: as two four-lane AVX2 vectors and, for
// CPUs with AVX-512, as one eight-lane vector (half the instructions; the passes are bound by
// them once the values take two bytes). A row's products are the same in both; a column's
// sums are taken over four or eight lanes, so the two sets differ in the last bits. One set
// is chosen per machine (FloatFactor::wide_half_kernels), and the results do not depend on
// the team either way.
#if defined(__x86_64__)
#define LFDEM_HALF __attribute__((target("avx2,fma,f16c")))
namespace half {

LFDEM_HALF inline double one(std::uint16_t v) { return _cvtsh_ss(v); }
LFDEM_HALF inline __m256 load8(const std::uint16_t* p) {
  return _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
}

namespace avx2 {
// Eight values as rows 0-3 and 4-7; a sum accumulates both halves into four lanes, low first.
struct Vals {
  __m256d lo, hi;
};
using Acc = __m256d;
LFDEM_HALF inline Vals load_half(const std::uint16_t* p) {
  const __m256 f = load8(p);
  return {_mm256_cvtps_pd(_mm256_castps256_ps128(f)), _mm256_cvtps_pd(_mm256_extractf128_ps(f, 1))};
}
LFDEM_HALF inline Vals load(const double* p) { return {_mm256_loadu_pd(p), _mm256_loadu_pd(p + 4)}; }
LFDEM_HALF inline void store(double* p, Vals v) {
  _mm256_storeu_pd(p, v.lo);
  _mm256_storeu_pd(p + 4, v.hi);
}
LFDEM_HALF inline Vals splat(double a) { return {_mm256_set1_pd(a), _mm256_set1_pd(a)}; }
LFDEM_HALF inline Vals fmadd(Vals a, Vals b, Vals c) {
  return {_mm256_fmadd_pd(a.lo, b.lo, c.lo), _mm256_fmadd_pd(a.hi, b.hi, c.hi)};
}
LFDEM_HALF inline Vals fnmadd(Vals a, Vals b, Vals c) {
  return {_mm256_fnmadd_pd(a.lo, b.lo, c.lo), _mm256_fnmadd_pd(a.hi, b.hi, c.hi)};
}
LFDEM_HALF inline Acc acc_zero() { return _mm256_setzero_pd(); }
LFDEM_HALF inline Acc accumulate(Vals l, Vals y, Acc s) {
  return _mm256_fmadd_pd(l.hi, y.hi, _mm256_fmadd_pd(l.lo, y.lo, s));
}
LFDEM_HALF inline double total(Acc v) {
  alignas(32) double d[4];
  _mm256_store_pd(d, v);
  return (d[0] + d[1]) + (d[2] + d[3]);
}

#include "half_kernels.inc"
}  // namespace avx2

#undef LFDEM_HALF
#define LFDEM_HALF __attribute__((target("avx512f,avx512vl,avx2,fma,f16c")))
// GCC 12's _mm512_cvtps_pd starts from _mm512_undefined_pd(), which -Wmaybe-uninitialized
// flags in every caller.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
namespace avx512 {
// Eight values in one vector; a sum accumulates eight lanes.
using Vals = __m512d;
using Acc = __m512d;
LFDEM_HALF inline Vals load_half(const std::uint16_t* p) { return _mm512_cvtps_pd(load8(p)); }
LFDEM_HALF inline Vals load(const double* p) { return _mm512_loadu_pd(p); }
LFDEM_HALF inline void store(double* p, Vals v) { _mm512_storeu_pd(p, v); }
LFDEM_HALF inline Vals splat(double a) { return _mm512_set1_pd(a); }
LFDEM_HALF inline Vals fmadd(Vals a, Vals b, Vals c) { return _mm512_fmadd_pd(a, b, c); }
LFDEM_HALF inline Vals fnmadd(Vals a, Vals b, Vals c) { return _mm512_fnmadd_pd(a, b, c); }
LFDEM_HALF inline Acc acc_zero() { return _mm512_setzero_pd(); }
LFDEM_HALF inline Acc accumulate(Vals l, Vals y, Acc s) { return _mm512_fmadd_pd(l, y, s); }
LFDEM_HALF inline double total(Acc v) {
  alignas(64) double d[8];
  _mm512_store_pd(d, v);
  return ((d[0] + d[1]) + (d[2] + d[3])) + ((d[4] + d[5]) + (d[6] + d[7]));
}

#include "half_kernels.inc"
}  // namespace avx512
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#undef LFDEM_HALF
#define LFDEM_HALF __attribute__((target("avx2,fma,f16c")))

// Half-precision bits of x / scale, column by column (compress()).
LFDEM_HALF void encode(const float* x, float inverse_scale, std::uint16_t* h, int n) {
  const __m256 s = _mm256_set1_ps(inverse_scale);
  int i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m128i v = _mm256_cvtps_ph(_mm256_mul_ps(_mm256_loadu_ps(x + i), s), _MM_FROUND_TO_NEAREST_INT);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(h + i), v);
  }
  for (; i < n; ++i) h[i] = _cvtss_sh(x[i] * inverse_scale, _MM_FROUND_TO_NEAREST_INT);
}
LFDEM_HALF double value(std::uint16_t h, float scale) { return one(h) * scale; }

}  // namespace half
// AVX2 and FMA from the compiler's CPU model (which checks that the OS saves the vector
// registers); F16C from CPUID leaf 1 (ECX bit 29), as clang's model does not name it.
bool half_supported() {
  unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
  const bool f16c = __get_cpuid(1, &eax, &ebx, &ecx, &edx) && (ecx & (1u << 29)) != 0;
  return f16c && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}
bool wide_half_supported() {
  return half_supported() && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl");
}
#else
bool half_supported() { return false; }
bool wide_half_supported() { return false; }
#endif

// Both kernels take the columns of a supernode four at a time so that each value of the
// buffers is loaded and stored once per four columns of L; K (1 or 2) right-hand sides share
// every load of L.
//
// Part of one supernode (first + 1 == last) may be done at a time, for the wide supernodes of
// the serial top: diag false skips the diagonal block, and the rows below it are limited to
// [r0, r1) (r1 < 0: all) forward, the columns to [c0, c1) (a multiple of 4; c1 < 0: all)
// backward. The products of a row (forward) or a column (backward) are the same whichever range
// holds it.
template <int K>
inline __attribute__((always_inline)) void forward(const Layout& L, int first, int last,
                                                   double* const* y, double* const* acc,
                                                   double* const* t, bool diag = true,
                                                   int r0 = 0, int r1 = -1) {
  double* y0 = y[0];
  double* y1 = y[K - 1];
  double* a0 = acc[0];
  double* a1 = acc[K - 1];
  double* t0 = t[0];
  double* t1 = t[K - 1];
  for (int sn = first; sn < last; ++sn) {
    const int k1 = L.super[sn], ncol = L.super[sn + 1] - k1;
    const int psi = L.pi[sn], nrow = L.pi[sn + 1] - psi, m = nrow - ncol;
    const float* block = L.x + L.px[sn];
    // Diagonal block: y[k1 ..] = L_dd^-1 y[k1 ..], column by column.
    for (int c = 0; diag && c < ncol; ++c) {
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
    const int lo = r0, hi = r1 < 0 ? m : std::min(r1, m);
    if (lo >= hi) continue;
    // Rows below: t = L_od y[k1 ..], then scattered into y.
    std::fill(t0 + lo, t0 + hi, 0.0);
    if constexpr (K == 2) std::fill(t1 + lo, t1 + hi, 0.0);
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
      for (int r = lo; r < hi; ++r) {
        const double la = a[r], lb = b[r], ld = d[r], le = e[r];
        t0[r] += la * u0 + lb * u1 + ld * u2 + le * u3;
        if constexpr (K == 2) t1[r] += la * w0 + lb * w1 + ld * w2 + le * w3;
      }
    }
    for (; c < ncol; ++c) {
      const float* a = od + static_cast<long>(c) * nrow;
      const double u = y0[k1 + c], w = y1[k1 + c];
#pragma omp simd
      for (int r = lo; r < hi; ++r) {
        const double la = a[r];
        t0[r] += la * u;
        if constexpr (K == 2) t1[r] += la * w;
      }
    }
    const int* rows = L.s + psi + ncol;
    const int own = L.split[sn];
    for (int r = lo; r < std::min(own, hi); ++r) {
      y0[rows[r]] -= t0[r];
      if constexpr (K == 2) y1[rows[r]] -= t1[r];
    }
    for (int r = std::max(own, lo); r < hi; ++r) {
      a0[rows[r]] -= t0[r];
      if constexpr (K == 2) a1[rows[r]] -= t1[r];
    }
  }
}

template <int K>
inline __attribute__((always_inline)) void backward(const Layout& L, int first, int last,
                                                    double* const* y, double* const* t,
                                                    bool diag = true, int c0 = 0, int c1 = -1) {
  double* y0 = y[0];
  double* y1 = y[K - 1];
  double* t0 = t[0];
  double* t1 = t[K - 1];
  for (int sn = last - 1; sn >= first; --sn) {
    const int k1 = L.super[sn], ncol = L.super[sn + 1] - k1;
    const int psi = L.pi[sn], nrow = L.pi[sn + 1] - psi, m = nrow - ncol;
    const float* block = L.x + L.px[sn];
    const int cend = c1 < 0 ? ncol : std::min(c1, ncol);
    if (m > 0 && c0 < cend) {
      // y[k1 ..] -= L_od^T y[rows below], with those rows gathered first.
      const int* rows = L.s + psi + ncol;
      for (int r = 0; r < m; ++r) {
        t0[r] = y0[rows[r]];
        if constexpr (K == 2) t1[r] = y1[rows[r]];
      }
      const float* od = block + ncol;
      int c = c0;
      for (; c + 4 <= cend; c += 4) {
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
      for (; c < cend; ++c) {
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
    for (int c = ncol - 1; diag && c >= 0; --c) {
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

LFDEM_KERNEL void forward_1(const Layout& L, int first, int last, double* const* y,
                            double* const* acc, double* const* t, bool diag, int r0, int r1) {
  forward<1>(L, first, last, y, acc, t, diag, r0, r1);
}
LFDEM_KERNEL void forward_2(const Layout& L, int first, int last, double* const* y,
                            double* const* acc, double* const* t, bool diag, int r0, int r1) {
  forward<2>(L, first, last, y, acc, t, diag, r0, r1);
}
LFDEM_KERNEL void backward_1(const Layout& L, int first, int last, double* const* y,
                             double* const* t, bool diag, int c0, int c1) {
  backward<1>(L, first, last, y, t, diag, c0, c1);
}
LFDEM_KERNEL void backward_2(const Layout& L, int first, int last, double* const* y,
                             double* const* t, bool diag, int c0, int c1) {
  backward<2>(L, first, last, y, t, diag, c0, c1);
}

// The passes for k columns, on whichever values the layout holds.
void forward_k(int k, const Layout& L, int first, int last, double* const* y, double* const* acc,
               double* const* t, bool diag, int r0, int r1) {
#if defined(__x86_64__)
  if (L.h) {
    if (L.wide) {
      if (k == 2) half::avx512::forward<2>(L, first, last, y, acc, t, diag, r0, r1);
      else half::avx512::forward<1>(L, first, last, y, acc, t, diag, r0, r1);
    } else {
      if (k == 2) half::avx2::forward<2>(L, first, last, y, acc, t, diag, r0, r1);
      else half::avx2::forward<1>(L, first, last, y, acc, t, diag, r0, r1);
    }
    return;
  }
#endif
  if (k == 2) forward_2(L, first, last, y, acc, t, diag, r0, r1);
  else forward_1(L, first, last, y, acc, t, diag, r0, r1);
}
void backward_k(int k, const Layout& L, int first, int last, double* const* y, double* const* t,
                bool diag, int c0, int c1) {
#if defined(__x86_64__)
  if (L.h) {
    if (L.wide) {
      if (k == 2) half::avx512::backward<2>(L, first, last, y, t, diag, c0, c1);
      else half::avx512::backward<1>(L, first, last, y, t, diag, c0, c1);
    } else {
      if (k == 2) half::avx2::backward<2>(L, first, last, y, t, diag, c0, c1);
      else half::avx2::backward<1>(L, first, last, y, t, diag, c0, c1);
    }
    return;
  }
#endif
  if (k == 2) backward_2(L, first, last, y, t, diag, c0, c1);
  else backward_1(L, first, last, y, t, diag, c0, c1);
}

// Pieces of a wide diagonal block (columns k1 .., nrow rows per column of L, yk = y + k1):
//   diag_rows: forward, y[r] -= L[r][c] y[c] for the columns [ca, cb) and rows [r0, r1), the
//     columns in ascending order for every row, as the whole-block loop does;
//   diag_sums: backward, s[c] = sum over rows [r0, r1) of L[r][c] y[r] for columns [c0, c1).
template <int K>
inline __attribute__((always_inline)) void diag_rows_k(const float* block, int nrow,
                                                       double* const* yk, int ca, int cb, int r0,
                                                       int r1) {
  double* y0 = yk[0];
  double* y1 = yk[K - 1];
  for (int c = ca; c < cb; ++c) {
    const float* col = block + static_cast<long>(c) * nrow;
    const double v0 = y0[c], v1 = y1[c];
#pragma omp simd
    for (int r = r0; r < r1; ++r) {
      const double l = col[r];
      y0[r] -= l * v0;
      if constexpr (K == 2) y1[r] -= l * v1;
    }
  }
}
template <int K>
inline __attribute__((always_inline)) void diag_sums_k(const float* block, int nrow,
                                                       double* const* yk, int c0, int c1, int r0,
                                                       int r1, double* const* sums) {
  const double* y0 = yk[0];
  const double* y1 = yk[K - 1];
  for (int c = c0; c < c1; ++c) {
    const float* col = block + static_cast<long>(c) * nrow;
    double s0 = 0, z0 = 0;
#pragma omp simd reduction(+ : s0, z0)
    for (int r = r0; r < r1; ++r) {
      const double l = col[r];
      s0 += l * y0[r];
      if constexpr (K == 2) z0 += l * y1[r];
    }
    sums[0][c] = s0;
    if constexpr (K == 2) sums[1][c] = z0;
  }
}
LFDEM_KERNEL void diag_rows_float(int k, const float* block, int nrow, double* const* yk, int ca,
                                  int cb, int r0, int r1) {
  if (k == 2) diag_rows_k<2>(block, nrow, yk, ca, cb, r0, r1);
  else diag_rows_k<1>(block, nrow, yk, ca, cb, r0, r1);
}
LFDEM_KERNEL void diag_sums_float(int k, const float* block, int nrow, double* const* yk, int c0,
                                  int c1, int r0, int r1, double* const* sums) {
  if (k == 2) diag_sums_k<2>(block, nrow, yk, c0, c1, r0, r1, sums);
  else diag_sums_k<1>(block, nrow, yk, c0, c1, r0, r1, sums);
}
// The pieces of supernode sn's diagonal block (yk = y + its first column), on either values.
void diag_rows(int k, const Layout& L, int sn, double* const* yk, int ca, int cb, int r0, int r1) {
#if defined(__x86_64__)
  if (L.h) {
    if (L.wide) {
      if (k == 2) half::avx512::diag_rows<2>(L, sn, yk, ca, cb, r0, r1);
      else half::avx512::diag_rows<1>(L, sn, yk, ca, cb, r0, r1);
    } else {
      if (k == 2) half::avx2::diag_rows<2>(L, sn, yk, ca, cb, r0, r1);
      else half::avx2::diag_rows<1>(L, sn, yk, ca, cb, r0, r1);
    }
    return;
  }
#endif
  diag_rows_float(k, L.x + L.px[sn], L.pi[sn + 1] - L.pi[sn], yk, ca, cb, r0, r1);
}
void diag_sums(int k, const Layout& L, int sn, double* const* yk, int c0, int c1, int r0, int r1,
               double* const* sums) {
#if defined(__x86_64__)
  if (L.h) {
    if (L.wide) {
      if (k == 2) half::avx512::diag_sums<2>(L, sn, yk, c0, c1, r0, r1, sums);
      else half::avx512::diag_sums<1>(L, sn, yk, c0, c1, r0, r1, sums);
    } else {
      if (k == 2) half::avx2::diag_sums<2>(L, sn, yk, c0, c1, r0, r1, sums);
      else half::avx2::diag_sums<1>(L, sn, yk, c0, c1, r0, r1, sums);
    }
    return;
  }
#endif
  diag_sums_float(k, L.x + L.px[sn], L.pi[sn + 1] - L.pi[sn], yk, c0, c1, r0, r1, sums);
}
// L(c, c) of supernode sn, c counted from its first column.
double pivot(const Layout& L, int sn, int c) {
  const long at = L.px[sn] + static_cast<long>(c) * (L.pi[sn + 1] - L.pi[sn]) + c;
#if defined(__x86_64__)
  if (L.h) return half::value(L.h[at], L.scale[L.super[sn] + c]);
#endif
  return L.x[at];
}

// Supernode s's parent in the elimination tree (the supernode of its first row below the
// diagonal block), -1 for a root.
std::vector<int> supernode_parents(int nsuper, const int* super, const int* pi, const int* s,
                                   int n) {
  std::vector<int> of_column(n);
  for (int sn = 0; sn < nsuper; ++sn)
    for (int c = super[sn]; c < super[sn + 1]; ++c) of_column[c] = sn;
  std::vector<int> parent(nsuper, -1);
  for (int sn = 0; sn < nsuper; ++sn) {
    const int ncol = super[sn + 1] - super[sn];
    if (pi[sn + 1] - pi[sn] > ncol) parent[sn] = of_column[s[pi[sn] + ncol]];
  }
  return parent;
}

}  // namespace

void FloatFactor::schedule(const int* super, const int* pi, const int* s) {
  const int ns = nsuper_;
  for (auto& b : bins_) b.clear();
  top_.clear();
  top_cols_.clear();
  split_.resize(ns);
  for (int sn = 0; sn < ns; ++sn)
    split_[sn] = (pi[sn + 1] - pi[sn]) - (super[sn + 1] - super[sn]);
  const std::vector<int> parent = supernode_parents(ns, super, pi, s, n_);
  // The split needs postordered supernodes (every subtree a contiguous range ending at its root)
  // with sorted rows; CHOLMOD's analysis gives both, and without them everything is serial.
  bool usable = true;
  std::vector<int> first(ns), count(ns, 1);
  for (int sn = 0; sn < ns; ++sn) first[sn] = sn;
  std::vector<double> work(ns), subtree(ns);
  for (int sn = 0; sn < ns && usable; ++sn) {
    const int ncol = super[sn + 1] - super[sn], nrow = pi[sn + 1] - pi[sn];
    for (int r = pi[sn] + 1; r < pi[sn + 1]; ++r) usable = usable && s[r] > s[r - 1];
    if (parent[sn] != -1 && parent[sn] <= sn) usable = false;
    work[sn] = static_cast<double>(nrow) * ncol;
  }
  if (usable) {
    for (int sn = 0; sn < ns; ++sn) subtree[sn] = work[sn];
    for (int sn = 0; sn < ns; ++sn)
      if (const int p = parent[sn]; p != -1) {
        first[p] = std::min(first[p], first[sn]);
        count[p] += count[sn];
        subtree[p] += subtree[sn];
      }
    for (int sn = 0; sn < ns; ++sn) usable = usable && count[sn] == sn - first[sn] + 1;
  }
  if (usable && ns > 1) {
    std::vector<std::vector<int>> children(ns);
    std::vector<int> roots;
    for (int sn = 0; sn < ns; ++sn) (parent[sn] == -1 ? roots : children[parent[sn]]).push_back(sn);
    // Greedy: split the heaviest subtree into its children (its root joining the serial top)
    // and pack the subtrees into the bins, heaviest first into the lighter bin; keep the
    // partition with the smallest estimated time, top plus heaviest bin.
    std::vector<int> front = roots, best_front;
    std::vector<int> best_bin;
    double top_work = 0, best_cost = 1e300;
    auto heavier = [&](int a, int b) { return subtree[a] != subtree[b] ? subtree[a] > subtree[b] : a < b; };
    for (int round = 0; round < 256 && !front.empty(); ++round) {
      std::sort(front.begin(), front.end(), heavier);
      double load[kBins] = {0, 0};
      std::vector<int> bin(front.size());
      for (size_t q = 0; q < front.size(); ++q) {
        const int b = load[1] < load[0] ? 1 : 0;
        bin[q] = b;
        load[b] += subtree[front[q]];
      }
      const double cost = top_work + std::max(load[0], load[1]);
      if (cost < best_cost) {
        best_cost = cost;
        best_front = front;
        best_bin = bin;
      }
      const int r = front.front();
      if (children[r].empty()) break;
      front.erase(front.begin());
      top_work += work[r];
      front.insert(front.end(), children[r].begin(), children[r].end());
    }
    std::vector<char> in_bin(ns, 0);
    for (size_t q = 0; q < best_front.size(); ++q) {
      const int root = best_front[q];
      bins_[best_bin[q]].push_back({first[root], root + 1});
      const int hi = super[root + 1];
      for (int sn = first[root]; sn <= root; ++sn) {
        in_bin[sn] = 1;
        const int ncol = super[sn + 1] - super[sn];
        const int* rows = s + pi[sn] + ncol;
        const int m = pi[sn + 1] - pi[sn] - ncol;
        split_[sn] = static_cast<int>(std::lower_bound(rows, rows + m, hi) - rows);
      }
    }
    for (auto& b : bins_) std::sort(b.begin(), b.end());
    for (int sn = 0; sn < ns;) {
      if (in_bin[sn]) {
        ++sn;
        continue;
      }
      int end = sn;
      while (end < ns && !in_bin[end]) ++end;
      top_.push_back({sn, end});
      top_cols_.push_back({super[sn], super[end]});
      sn = end;
    }
  } else {
    top_.push_back({0, ns});
    top_cols_.push_back({0, n_});
  }
}

bool FloatFactor::load_structure(const cholmod_factor& L) {
  ready_ = false;
  a_map_ok_ = false;
  a_map_nnz_ = 0;
  // A supernodal symbolic factor is always for LL^T (CHOLMOD has no supernodal LDL^T).
  if (!L.is_super || L.itype != CHOLMOD_INT) return false;
  if (!(L.xtype == CHOLMOD_REAL && L.is_ll) && L.xtype != CHOLMOD_PATTERN) return false;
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
    for (int b = 0; b < kBins; ++b) {
      t_[b][q].assign(std::max(widest, 1), 0.0);
      acc_[b][q].assign(n_, 0.0);
    }
  }
  int widest_cols = 1;
  for (int sn = 0; sn < nsuper_; ++sn) widest_cols = std::max(widest_cols, super_[sn + 1] - super_[sn]);
  for (int q = 0; q < 2; ++q) {
    sums_[q].assign(widest_cols, 0.0);
    inner_[q].assign(widest_cols, 0.0);
    sums_inner_[q] = inner_[q].data();
  }
  schedule(super_.data(), pi_.data(), s_.data());
  entries_ = static_cast<size_t>(px_[nsuper_]);
  scale_.assign(n_, 1.0f);
  decltype(half_)().swap(half_);
  release_values();
  return true;
}

void FloatFactor::load_values(const cholmod_factor& L) { convert(L, false); }

// values_ of entries_ floats, not zeroed; a new size is a fresh allocation, not one grown beside
// the old (which would double the peak).
void FloatFactor::size_values() {
  if (values_.size() == entries_) return;
  decltype(values_)().swap(values_);
  values_.resize(entries_);
}

void FloatFactor::take_values(cholmod_factor& L) { convert(L, true); }

void FloatFactor::release_values() {
  ready_ = false;
  release_half();
  // The pages go back, the allocation stays: the next copy of the same size is faulted in as
  // huge pages again instead of as a fresh mapping's 4 KiB pages.
  drop_huge_extents(reinterpret_cast<char*>(values_.data()), values_.size() * sizeof(float));
}

// The copy goes in slices of 2 MiB of doubles; after each, the whole huge-page extents of L.x
// read so far are given back (drop_huge_extents: they read as zeros afterwards and cost no
// resident memory until written). The values copied are the same either way, so results do not
// depend on release_source.
void FloatFactor::convert(const cholmod_factor& L, bool release_source) {
  ready_ = false;
  compressed_ = false;
  size_values();
  const double* x = static_cast<const double*>(L.x);
  char* dropped = reinterpret_cast<char*>(L.x);  // the first byte not yet given back
  constexpr size_t kSlice = size_t(1) << 18;
  for (size_t k0 = 0; k0 < entries_; k0 += kSlice) {
    const size_t k1 = std::min(entries_, k0 + kSlice);
    for (size_t k = k0; k < k1; ++k) values_[k] = static_cast<float>(x[k]);
    if (release_source)
      dropped = drop_huge_extents(dropped, static_cast<size_t>(reinterpret_cast<const char*>(x + k1) - dropped));
  }
  ready_ = true;
}

// Column by column; after each supernode the whole huge-page extents of the single-precision
// values converted so far go back (drop_huge_extents), so that the two copies never occupy
// memory in full together.
bool FloatFactor::compress(std::size_t min_bytes, ThreadTeam* team) {
#if defined(__x86_64__)
  if (!ready_ || compressed_ || entries_ * sizeof(float) < min_bytes || !half_supported()) return false;
  if (half_.size() != entries_) {
    decltype(half_)().swap(half_);
    half_.resize(entries_);
  }
  // Two parts at the supernode that halves the entries, each column converted alike by either.
  int mid = 0;
  while (mid < nsuper_ && 2 * static_cast<std::size_t>(px_[mid]) < entries_) ++mid;
  auto part = [&](int task) { compress_range(task == 0 ? 0 : mid, task == 0 ? mid : nsuper_); };
  run_tasks(team, 2, part);
  compressed_ = true;
  return true;
#else
  (void)min_bytes;
  (void)team;
  return false;
#endif
}

bool FloatFactor::wide_half_kernels_supported() { return wide_half_supported(); }

void FloatFactor::release_half() {
  compressed_ = false;
  drop_huge_extents(reinterpret_cast<char*>(half_.data()), half_.size() * sizeof(std::uint16_t));
}

void FloatFactor::compress_range(int first, int last) {
#if defined(__x86_64__)
  char* dropped = reinterpret_cast<char*>(values_.data() + px_[first]);
  for (int sn = first; sn < last; ++sn) {
    const int k1 = super_[sn], ncol = super_[sn + 1] - k1, nrow = pi_[sn + 1] - pi_[sn];
    for (int c = 0; c < ncol; ++c) {
      const long at = px_[sn] + static_cast<long>(c) * nrow;
      const float* col = values_.data() + at;
      float largest = 0;
      for (int r = 0; r < nrow; ++r) largest = std::max(largest, std::fabs(col[r]));
      int e = 0;
      if (largest > 0) std::frexp(largest, &e);  // largest in [2^(e-1), 2^e)
      const int shift = largest > 0 ? e - kHalfTopExponent : 0;
      scale_[k1 + c] = std::ldexp(1.0f, shift);
      half::encode(col, std::ldexp(1.0f, -shift), half_.data() + at, nrow);
    }
    const char* end = reinterpret_cast<const char*>(values_.data() + px_[sn + 1]);
    dropped = drop_huge_extents(dropped, static_cast<std::size_t>(end - dropped));
  }
#else
  (void)first;
  (void)last;
#endif
}

void FloatFactor::solve(int k, const double* const* b, double* const* x, ThreadTeam* team) {
  // y = P b, solve L L^T z = y, x = P^T z (CHOLMOD: row i of L L^T is row Perm[i] of A).
  for (int q = 0; q < k; ++q)
    for (int i = 0; i < n_; ++i) y_[q][i] = b[q][perm_[i]];
  Layout layout{super_.data(), pi_.data(), px_.data(), s_.data(), values_.data(), split_.data()};
  if (compressed_) {
    layout.h = half_.data();
    layout.scale = scale_.data();
    layout.wide = wide_half_;
  }
  double* y[2] = {y_[0].data(), y_[1].data()};
  auto t_of = [&](int bin, double** t) {
    t[0] = t_[bin][0].data();
    t[1] = t_[bin][1].data();
  };
  auto acc_of = [&](int bin, double** a) {
    a[0] = acc_[bin][0].data();
    a[1] = acc_[bin][1].data();
  };
  auto forward_bin = [&](int bin) {
    double *t[2], *a[2];
    t_of(bin, t);
    acc_of(bin, a);
    for (int q = 0; q < k; ++q)
      for (const auto& c : top_cols_) std::fill(a[q] + c.first, a[q] + c.second, 0.0);
    for (const auto& r : bins_[bin]) {
      forward_k(k, layout, r.first, r.second, y, a, t, true, 0, -1);
    }
  };
  auto backward_bin = [&](int bin) {
    double* t[2];
    t_of(bin, t);
    for (auto r = bins_[bin].rbegin(); r != bins_[bin].rend(); ++r) {
      backward_k(k, layout, r->first, r->second, y, t, true, 0, -1);
    }
  };
  const bool split = !bins_[0].empty() || !bins_[1].empty();
  if (split) {
    run_tasks(team, kBins, forward_bin);
    // The bins' updates of the top rows, in bin order.
    for (int q = 0; q < k; ++q)
      for (int bin = 0; bin < kBins; ++bin)
        for (const auto& c : top_cols_)
          for (int i = c.first; i < c.second; ++i) y_[q][i] += acc_[bin][q][i];
  }
  double *t[2], *a[2];
  t_of(0, t);
  acc_of(0, a);
  auto fwd = [&](int first, int last, bool diag, int r0, int r1) {
    forward_k(k, layout, first, last, y, a, t, diag, r0, r1);
  };
  auto bwd = [&](int first, int last, double* const* tb, bool diag, int c0, int c1) {
    backward_k(k, layout, first, last, y, tb, diag, c0, c1);
  };
  // The top's wide supernodes share their rows below (forward) and their columns (backward)
  // between two tasks; the narrow ones, and everything with one thread, go in one call.
  const bool share = team && team->size() > 1;
  auto wide = [&](int sn, int* m, int* ncol) {
    *ncol = super_[sn + 1] - super_[sn];
    *m = pi_[sn + 1] - pi_[sn] - *ncol;
    return share && static_cast<long>(*m) * *ncol >= kWideEntries;
  };
  // A diagonal block of at least kWideColumns columns goes in chunks of kChunkColumns: forward,
  // each chunk's triangle, then its columns applied to the rows below the chunk, shared between
  // two threads (the same subtractions in the same order as the whole-block loop); backward, see
  // below.
  auto wide_diag = [&](int sn) { return super_[sn + 1] - super_[sn] >= kWideColumns; };
  auto diag_forward = [&](int sn) {
    const int k1 = super_[sn], ncol = super_[sn + 1] - k1;
    double* yk[2] = {y_[0].data() + k1, y_[1].data() + k1};
    for (int ca = 0; ca < ncol; ca += kChunkColumns) {
      const int cb = std::min(ncol, ca + kChunkColumns);
      for (int c = ca; c < cb; ++c) {
        const double d = pivot(layout, sn, c);
        for (int q = 0; q < k; ++q) yk[q][c] /= d;
        diag_rows(k, layout, sn, yk, c, c + 1, c + 1, cb);
      }
      if (cb == ncol) break;
      const int mid = cb + (ncol - cb) / 2;
      team->run(2, [&](int task) {
        diag_rows(k, layout, sn, yk, ca, cb, task == 0 ? cb : mid, task == 0 ? mid : ncol);
      });
    }
  };
  for (const auto& r : top_) {
    int run = r.first;
    for (int sn = r.first; sn < r.second; ++sn) {
      int m, ncol;
      const bool off = wide(sn, &m, &ncol), diag = share && wide_diag(sn);
      if (!off && !diag) continue;
      if (run < sn) fwd(run, sn, true, 0, -1);
      if (diag) diag_forward(sn);
      else fwd(sn, sn + 1, true, 0, 0);
      if (off) {
        const int half = m / 2;
        team->run(2, [&](int task) { fwd(sn, sn + 1, false, task == 0 ? 0 : half, task == 0 ? half : m); });
      } else {
        fwd(sn, sn + 1, false, 0, -1);
      }
      run = sn + 1;
    }
    if (run < r.second) fwd(run, r.second, true, 0, -1);
  }
  // Backward, a wide diagonal block's chunks from the last: the sums over the rows below the
  // chunk for each of its columns (shared between the team's threads by columns), then the
  // chunk's triangle. The split of each sum at the chunk's end depends on the block's width
  // alone, so one thread computes exactly what two do.
  auto diag_backward = [&](int sn) {
    const int k1 = super_[sn], ncol = super_[sn + 1] - k1;
    double* yk[2] = {y_[0].data() + k1, y_[1].data() + k1};
    double* sums[2] = {sums_[0].data(), sums_[1].data()};
    const int chunks = (ncol + kChunkColumns - 1) / kChunkColumns;
    for (int ch = chunks - 1; ch >= 0; --ch) {
      const int ca = ch * kChunkColumns, cb = std::min(ncol, ca + kChunkColumns);
      if (cb < ncol) {
        const int mid = ca + (cb - ca) / 2;
        auto part = [&](int task) {
          diag_sums(k, layout, sn, yk, task == 0 ? ca : mid, task == 0 ? mid : cb, cb, ncol, sums);
        };
        if (share) team->run(2, part);
        else {
          part(0);
          part(1);
        }
      } else {
        for (int q = 0; q < k; ++q) std::fill(sums[q] + ca, sums[q] + cb, 0.0);
      }
      for (int c = cb - 1; c >= ca; --c) {
        const double d = pivot(layout, sn, c);
        double inner[2];
        diag_sums(k, layout, sn, yk, c, c + 1, c + 1, cb, sums_inner_);
        for (int q = 0; q < k; ++q) {
          inner[q] = sums_inner_[q][c];
          yk[q][c] = (yk[q][c] - (inner[q] + sums[q][c])) / d;
        }
      }
    }
  };
  for (auto r = top_.rbegin(); r != top_.rend(); ++r) {
    int run = r->second;
    for (int sn = r->second - 1; sn >= r->first; --sn) {
      int m, ncol;
      const bool off = wide(sn, &m, &ncol) && ncol >= 8, diag = wide_diag(sn);
      if (!off && !diag) continue;
      if (sn + 1 < run) bwd(sn + 1, run, t, true, 0, -1);
      if (off) {
        const int half = ncol / 8 * 4;
        team->run(2, [&](int task) {
          double* tb[2] = {t_[task][0].data(), t_[task][1].data()};
          bwd(sn, sn + 1, tb, false, task == 0 ? 0 : half, task == 0 ? half : ncol);
        });
      } else {
        bwd(sn, sn + 1, t, false, 0, -1);
      }
      if (diag) diag_backward(sn);
      else bwd(sn, sn + 1, t, true, 0, 0);
      run = sn;
    }
    if (r->first < run) bwd(r->first, run, t, true, 0, -1);
  }
  if (split) {
    run_tasks(team, kBins, backward_bin);
  }
  for (int q = 0; q < k; ++q)
    for (int i = 0; i < n_; ++i) x[q][perm_[i]] = y_[q][i];
}

}  // namespace lfdem::detail
