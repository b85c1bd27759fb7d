#include "sym_matrix.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "geometry.hpp"

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace lfdem::detail {

void SymBlockMatrix::set_pattern(int particles, const std::vector<std::pair<int, int>>& pairs) {
  particles_ = particles;
  clear_terms();
  terms_form_ = false;
  std::vector<int> count(particles, 0);
  for (const auto& p : pairs) ++count[p.first];
  slot_col_.resize(pairs.size());
  slot_rank_.resize(pairs.size());
  std::vector<int> seen(particles, 0);
  for (size_t k = 0; k < pairs.size(); ++k) {
    slot_col_[k] = pairs[k].first;
    slot_rank_[k] = seen[pairs[k].first]++;
  }
  const int n = 6 * particles;
  col_ptr_.assign(n + 1, 0);
  for (int i = 0; i < particles; ++i)
    for (int c = 0; c < 6; ++c) col_ptr_[6 * i + c + 1] = (6 - c) + 6 * count[i];
  for (int k = 0; k < n; ++k) col_ptr_[k + 1] += col_ptr_[k];
  row_idx_.assign(col_ptr_[n], 0);
  std::vector<int> first(particles + 1, 0);  // first pair slot of each column particle
  for (size_t k = pairs.size(); k-- > 0;) first[pairs[k].first] = static_cast<int>(k);
  for (int i = 0; i < particles; ++i) {
    for (int c = 0; c < 6; ++c) {
      int pos = col_ptr_[6 * i + c];
      for (int r = c; r < 6; ++r) row_idx_[pos++] = 6 * i + r;
      for (int q = 0; q < count[i]; ++q) {
        const int j = pairs[first[i] + q].second;
        for (int r = 0; r < 6; ++r) row_idx_[pos++] = 6 * j + r;
      }
    }
  }
  values_.assign(row_idx_.size(), 0.0);
  // The column where the two halves of the split product meet: about half the entries before
  // it, on a particle boundary.
  split_col_ = n;
  for (int i = 0; i < particles; ++i)
    if (2L * col_ptr_[6 * i] >= static_cast<long>(col_ptr_[n])) {
      split_col_ = 6 * i;
      break;
    }
}

SymBlockMatrix::Mat6 SymBlockMatrix::PairTerms::block() const {
  const Eigen::Vector3d v(n[0], n[1], n[2]);
  const Eigen::Matrix3d P = v * v.transpose();
  const Eigen::Matrix3d Q = Eigen::Matrix3d::Identity() - P;
  const Eigen::Matrix3d nx = cross_matrix(v);
  Mat6 b;
  b.block<3, 3>(0, 0) = xa * P + ya * Q;
  b.block<3, 3>(0, 3) = yb21 * nx;
  b.block<3, 3>(3, 0) = -yb12 * nx;
  b.block<3, 3>(3, 3) = yc * Q;
  return b;
}

// The terms' arrays keep their entries (set_zero_for_terms sizes them, and every entry is then
// set): zeroing them here would put all their cache lines in this thread's cache before the
// assembly's second part writes half of them on another core.
void SymBlockMatrix::clear_terms() {
  term_start_.assign(particles_ + 1, 0);
  terms_closed_ = false;
  values_stale_ = false;
}

void SymBlockMatrix::set_zero() {
  std::fill(values_.begin(), values_.end(), 0.0);
  clear_terms();
  terms_form_ = false;
}

void SymBlockMatrix::set_zero_for_terms(int terms, int part_split) {
  part_split_ = part_split;
  clear_terms();
  terms_.resize(terms);
  term_slot_.resize(terms);
  term_j_.resize(terms);
  diag_.assign(static_cast<size_t>(21) * particles_, 0.0);
  diag_part_.resize(static_cast<size_t>(21) * (particles_ - part_split_));
  terms_form_ = true;
  values_stale_ = true;
}

void SymBlockMatrix::begin_part(int part) {
  if (part == 1) std::fill(diag_part_.begin(), diag_part_.end(), 0.0);
}

namespace {
// Offset of column c's diagonal entry in a compact diagonal block (column c holds rows c..5).
constexpr int kDiagColumn[6] = {0, 6, 11, 15, 18, 20};
}  // namespace

void SymBlockMatrix::add_diagonal(int i, const Mat6& b, int part) {
  // Part 1's sums go to diag_part_, in the compact layout.
  double* d = terms_form_ && part == 1 ? &diag_part_[21 * static_cast<size_t>(i - part_split_)] : nullptr;
  for (int c = 0; c < 6; ++c) {
    double* v = d ? d + kDiagColumn[c] : diagonal_column(i, c);
    for (int r = c; r < 6; ++r) v[r - c] += b(r, c);
  }
  // (Nothing shared is written here: the parts run at once. close_pair_terms() marks the stored
  // triangle stale.)
}

const double* SymBlockMatrix::diagonal_column(int i, int c) const {
  if (terms_form_) return &diag_[21 * static_cast<size_t>(i) + kDiagColumn[c]];
  return &values_[col_ptr_[6 * i + c]];
}
double* SymBlockMatrix::diagonal_column(int i, int c) {
  return const_cast<double*>(std::as_const(*this).diagonal_column(i, c));
}

void SymBlockMatrix::add_diagonal_entry(int k, double v) {
  *diagonal_column(k / 6, k % 6) += v;
  if (terms_form_) values_stale_ = true;
}

void SymBlockMatrix::add_diagonal_entries(int i, const double (&v)[6]) {
  for (int c = 0; c < 6; ++c) *diagonal_column(i, c) += v[c];
  if (terms_form_) values_stale_ = true;
}

SymBlockMatrix::Mat6 SymBlockMatrix::diagonal_block(int i) const {
  Mat6 b;
  for (int c = 0; c < 6; ++c) {
    const double* d = diagonal_column(i, c);
    for (int r = c; r < 6; ++r) b(r, c) = b(c, r) = d[r - c];
  }
  return b;
}

void SymBlockMatrix::add_pair_block(int slot, const Mat6& b_ij) {
  const int i = slot_col_[slot];
  for (int c = 0; c < 6; ++c) {
    // Stored entry (row 6j + r, column 6i + c) is M(j,i)(r,c) = b_ij(c, r).
    double* v = &values_[col_ptr_[6 * i + c] + (6 - c) + 6 * slot_rank_[slot]];
    for (int r = 0; r < 6; ++r) v[r] += b_ij(c, r);
  }
}

void SymBlockMatrix::set_pair_terms(int k, int slot, const PairTerms& t) {
  terms_[k] = t;
  term_slot_[k] = slot;
  term_j_[k] = row_idx_[col_ptr_[6 * slot_col_[slot]] + 6 + 6 * slot_rank_[slot]] / 6;
}

void SymBlockMatrix::close_pair_terms() {
  const size_t first = static_cast<size_t>(21) * part_split_;
  for (size_t e = 0; e < diag_part_.size(); ++e) diag_[first + e] += diag_part_[e];
  for (const int slot : term_slot_) ++term_start_[slot_col_[slot] + 1];
  for (int i = 0; i < particles_; ++i) term_start_[i + 1] += term_start_[i];
  terms_closed_ = true;
  values_stale_ = true;
}

void SymBlockMatrix::fill_values() const {
  std::fill(values_.begin(), values_.end(), 0.0);
  for (int i = 0; i < particles_; ++i) {
    const double* d = &diag_[21 * static_cast<size_t>(i)];
    for (int c = 0; c < 6; ++c) {
      double* v = &values_[col_ptr_[6 * i + c]];
      for (int r = c; r < 6; ++r) v[r - c] = d[kDiagColumn[c] + r - c];
    }
  }
  for (size_t k = 0; k < terms_.size(); ++k) {
    const Mat6 b = terms_[k].block();
    const int slot = term_slot_[k];
    const int i = slot_col_[slot];
    for (int c = 0; c < 6; ++c) {
      double* v = &values_[col_ptr_[6 * i + c] + (6 - c) + 6 * slot_rank_[slot]];
      for (int r = 0; r < 6; ++r) v[r] = b(c, r);
    }
  }
  values_stale_ = false;
}

namespace {

// Rows [0, m) of the K columns of y (leading dimension ld) set to zero.
template <int K>
inline void zero_rows(double* y, int m, int ld) {
  for (int q = 0; q < K; ++q) std::fill(y + static_cast<size_t>(q) * ld, y + static_cast<size_t>(q) * ld + m, 0.0);
}

// Where particle i's pair blocks lie in the lower triangle: count blocks, column c of block b at
// col[c] + 6 b (its six rows), the first of those rows at row[6 b].
struct PairColumns {
  int count;
  const double* col[6];
  const int* row;
};
inline PairColumns pair_columns(const int* col_ptr, const int* rows, const double* v, int i) {
  const int c0 = 6 * i;
  PairColumns p;
  p.count = (col_ptr[c0 + 1] - col_ptr[c0] - 6) / 6;
  for (int c = 0; c < 6; ++c) p.col[c] = v + col_ptr[c0 + c] + (6 - c);
  p.row = rows + col_ptr[c0] + 6;
  return p;
}

// Particle i's six values of each of the K columns of x (xi), and the product of its diagonal
// block with them (yi): the lower triangle, column c's rows c .. 5 from col(c), each entry
// applied to both of its places, one multiply-add per term, fused (std::fma) for the kernels
// that fuse the rest.
template <int K, bool Fused, class Column>
inline __attribute__((always_inline)) void diagonal_product(int n, Column col, const double* x, int i,
                                                            double (&xi)[K][6], double (&yi)[K][6]) {
  auto madd = [](double a, double b, double c) { return Fused ? std::fma(a, b, c) : c + a * b; };
  const int c0 = 6 * i;
  for (int q = 0; q < K; ++q)
    for (int c = 0; c < 6; ++c) {
      xi[q][c] = x[static_cast<size_t>(q) * n + c0 + c];
      yi[q][c] = 0;
    }
  for (int c = 0; c < 6; ++c) {
    const double* d = col(c);
    for (int q = 0; q < K; ++q) yi[q][c] = madd(d[0], xi[q][c], yi[q][c]);
    for (int r = c + 1; r < 6; ++r)
      for (int q = 0; q < K; ++q) {
        yi[q][r] = madd(d[r - c], xi[q][c], yi[q][r]);
        yi[q][c] = madd(d[r - c], xi[q][r], yi[q][c]);
      }
  }
}

// The same for the stored triangle's diagonal block of particle i.
template <int K, bool Fused>
inline __attribute__((always_inline)) void diagonal_block(int n, const int* col_ptr, const double* v,
                                                          const double* x, int i, double (&xi)[K][6],
                                                          double (&yi)[K][6]) {
  diagonal_product<K, Fused>(n, [&](int c) { return v + col_ptr[6 * i + c]; }, x, i, xi, yi);
}

// Y = M X with the lower triangle in CSC, for the columns [c0, c1): column c adds its entries
// to rows r >= c of Y, stored at y[q * ld + r - off] (rows below off are never written). Every
// column 6i + c holds its diagonal-block rows 6i + c .. 6i + 5, then whole pair blocks of six
// consecutive rows, which the inner loop uses.
template <int K>
void multiply_lower(int n, const int* col_ptr, const int* rows, const double* v, const double* x,
                    double* y, int c0 = 0, int c1 = -1, int off = 0, int ld = -1) {
  if (c1 < 0) c1 = n;
  if (ld < 0) ld = n;
  zero_rows<K>(y, n - off, ld);
  for (int c = c0; c < c1; ++c) {
    int p = col_ptr[c];
    const int end = col_ptr[c + 1];
    double xc[K], yc[K];
    for (int q = 0; q < K; ++q) {
      xc[q] = x[static_cast<size_t>(q) * n + c];
      yc[q] = v[p] * xc[q];
    }
    // The rest of the diagonal block: rows c+1 .. 6i+5.
    const int block_end = c - c % 6 + 6;
    for (++p; p < end && rows[p] < block_end; ++p) {
      const int r = rows[p];
      for (int q = 0; q < K; ++q) {
        y[static_cast<size_t>(q) * ld + r - off] += v[p] * xc[q];
        yc[q] += v[p] * x[static_cast<size_t>(q) * n + r];
      }
    }
    for (; p < end; p += 6) {
      const int r0 = rows[p];
      for (int q = 0; q < K; ++q) {
        double* yq = y + static_cast<size_t>(q) * ld + r0 - off;
        const double* xq = x + static_cast<size_t>(q) * n + r0;
        double acc = 0;
        for (int r = 0; r < 6; ++r) {
          yq[r] += v[p + r] * xc[q];
          acc += v[p + r] * xq[r];
        }
        yc[q] += acc;
      }
    }
    for (int q = 0; q < K; ++q) y[static_cast<size_t>(q) * ld + c - off] += yc[q];
  }
}

// The same product particle by particle, for the particles [i0, i1): particle i's six x values
// and its six y sums stay in registers while its pair blocks go by, and each pair block (i, j)
// adds B x_i to y_j and B^T x_j to y_i with x_j and y_j loaded once per block (instead of once
// per column of the block).
template <int K>
void multiply_blocks(int n, const int* col_ptr, const int* rows, const double* v, const double* x,
                     double* y, int i0, int i1, int off, int ld) {
  zero_rows<K>(y, n - off, ld);
  for (int i = i0; i < i1; ++i) {
    const int c0 = 6 * i;
    double xi[K][6], yi[K][6];
    diagonal_block<K, false>(n, col_ptr, v, x, i, xi, yi);
    const PairColumns pc = pair_columns(col_ptr, rows, v, i);
    const double* const* vc = pc.col;
    for (int b = 0; b < pc.count; ++b) {
      const int r0 = pc.row[6 * b];
      const int e = 6 * b;
      for (int q = 0; q < K; ++q) {
        double* yj = y + static_cast<size_t>(q) * ld + r0 - off;
        const double* xj = x + static_cast<size_t>(q) * n + r0;
        double t[6];
        for (int r = 0; r < 6; ++r) t[r] = xj[r];
        for (int r = 0; r < 6; ++r) {
          double acc = 0;
          for (int c = 0; c < 6; ++c) acc += vc[c][e + r] * xi[q][c];
          yj[r] += acc;
        }
        for (int c = 0; c < 6; ++c) {
          double acc = 0;
          for (int r = 0; r < 6; ++r) acc += vc[c][e + r] * t[r];
          yi[q][c] += acc;
        }
      }
    }
    for (int q = 0; q < K; ++q)
      for (int c = 0; c < 6; ++c) y[static_cast<size_t>(q) * ld + c0 + c - off] += yi[q][c];
  }
}

#if defined(__x86_64__)
#define LFDEM_AVX2 __attribute__((target("avx2,fma")))
namespace avx2 {

// [sum of u0's lanes, of u1's, of u2's, of u3's], in a fixed order.
LFDEM_AVX2 inline __m256d lane_sums(__m256d u0, __m256d u1, __m256d u2, __m256d u3) {
  const __m256d a = _mm256_hadd_pd(u0, u1);  // u0 01, u1 01, u0 23, u1 23
  const __m256d b = _mm256_hadd_pd(u2, u3);
  return _mm256_add_pd(_mm256_permute2f128_pd(a, b, 0x20), _mm256_permute2f128_pd(a, b, 0x31));
}
LFDEM_AVX2 inline __m128d lane_sums(__m256d u0, __m256d u1) {
  const __m256d a = _mm256_hadd_pd(u0, u1);
  return _mm_add_pd(_mm256_castpd256_pd128(a), _mm256_extractf128_pd(a, 1));
}
// Column c's part of a pair block's two products for one right-hand side: y_j += b_c x_i(c) (rows
// 0-3 in y4, 4-5 in y2), and the terms of b_c . x_j, whose lanes sum to the dot product.
LFDEM_AVX2 inline __m256d column(const double* b, double xc, __m256d xj4, __m128d xj2, __m256d& y4,
                                 __m128d& y2) {
  const __m256d b4 = _mm256_loadu_pd(b);
  const __m128d b2 = _mm_loadu_pd(b + 4);
  y4 = _mm256_fmadd_pd(b4, _mm256_set1_pd(xc), y4);
  y2 = _mm_fmadd_pd(b2, _mm_set1_pd(xc), y2);
  return _mm256_fmadd_pd(b4, xj4, _mm256_insertf128_pd(_mm256_setzero_pd(), _mm_mul_pd(b2, xj2), 0));
}

// multiply_blocks below with the pair blocks in AVX2 lanes: rows 0-3 and 4-5 of a block's
// columns as one four- and one two-lane vector, so that B x_i takes 12 fused multiply-adds and
// B^T x_j six more, its sums taken across lanes in a fixed order. Same arguments and the same
// result to rounding; the same for any range of particles, as each particle's sums are.
template <int K>
LFDEM_AVX2 void multiply_blocks(int n, const int* col_ptr, const int* rows, const double* v,
                                const double* x, double* y, int i0, int i1, int off, int ld) {
  zero_rows<K>(y, n - off, ld);
  for (int i = i0; i < i1; ++i) {
    const int c0 = 6 * i;
    double xi[K][6], yi[K][6];
    diagonal_block<K, true>(n, col_ptr, v, x, i, xi, yi);
    __m256d s4[K];
    __m128d s2[K];
    for (int q = 0; q < K; ++q) {
      s4[q] = _mm256_setzero_pd();
      s2[q] = _mm_setzero_pd();
    }
    const PairColumns pc = pair_columns(col_ptr, rows, v, i);
    const double* const* vc = pc.col;
    for (int b = 0; b < pc.count; ++b) {
      const int r0 = pc.row[6 * b];
      const int e = 6 * b;
      for (int q = 0; q < K; ++q) {
        double* yj = y + static_cast<size_t>(q) * ld + r0 - off;
        const double* xj = x + static_cast<size_t>(q) * n + r0;
        const __m256d xj4 = _mm256_loadu_pd(xj);
        const __m128d xj2 = _mm_loadu_pd(xj + 4);
        __m256d y4 = _mm256_loadu_pd(yj);
        __m128d y2 = _mm_loadu_pd(yj + 4);
        const __m256d u0 = column(vc[0] + e, xi[q][0], xj4, xj2, y4, y2);
        const __m256d u1 = column(vc[1] + e, xi[q][1], xj4, xj2, y4, y2);
        const __m256d u2 = column(vc[2] + e, xi[q][2], xj4, xj2, y4, y2);
        const __m256d u3 = column(vc[3] + e, xi[q][3], xj4, xj2, y4, y2);
        s4[q] = _mm256_add_pd(s4[q], lane_sums(u0, u1, u2, u3));
        const __m256d u4 = column(vc[4] + e, xi[q][4], xj4, xj2, y4, y2);
        const __m256d u5 = column(vc[5] + e, xi[q][5], xj4, xj2, y4, y2);
        s2[q] = _mm_add_pd(s2[q], lane_sums(u4, u5));
        _mm256_storeu_pd(yj, y4);
        _mm_storeu_pd(yj + 4, y2);
      }
    }
    for (int q = 0; q < K; ++q) {
      alignas(32) double s[6];
      _mm256_store_pd(s, s4[q]);
      _mm_store_pd(s + 4, s2[q]);
      for (int c = 0; c < 6; ++c) y[static_cast<size_t>(q) * ld + c0 + c - off] += yi[q][c] + s[c];
    }
  }
}

}  // namespace avx2

// GCC 12's masked AVX-512 loads start from _mm512_undefined_pd(), which -Wmaybe-uninitialized
// flags in every caller.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#define LFDEM_AVX512 __attribute__((target("avx512f,avx2,fma")))
namespace avx512 {

// multiply_blocks with a block column's six rows in six lanes of an AVX-512 vector (masked
// loads and stores). B x_i goes straight into y_j; for B^T x_j, each column's lane-wise products
// are summed over all of particle i's blocks, and across the lanes once at the end, in a fixed
// order: the result is the same for any range of particles.
template <int K>
LFDEM_AVX512 void multiply_blocks(int n, const int* col_ptr, const int* rows, const double* v,
                                  const double* x, double* y, int i0, int i1, int off, int ld) {
  constexpr __mmask8 six = 0x3f;
  zero_rows<K>(y, n - off, ld);
  for (int i = i0; i < i1; ++i) {
    const int c0 = 6 * i;
    // s[q][c]: lane-wise terms of y_i(c) from the entries below the diagonal in column c (the
    // diagonal block's rows below c, then every pair block's six rows); yd[q]: the diagonal
    // block's lower triangle times x_i, lane r for row r.
    __m512d s[K][6], xb[K][6], xv[K], yd[K];
    for (int q = 0; q < K; ++q) {
      const double* xq = x + static_cast<size_t>(q) * n + c0;
      xv[q] = _mm512_maskz_loadu_pd(six, xq);
      yd[q] = _mm512_setzero_pd();
      for (int c = 0; c < 6; ++c) {
        s[q][c] = _mm512_setzero_pd();
        xb[q][c] = _mm512_set1_pd(xq[c]);
      }
    }
    // Diagonal block column c: rows c .. 5 stored from col_ptr[c0 + c], loaded into lanes c .. 5.
    for (int c = 0; c < 6; ++c) {
      const __mmask8 lower = static_cast<__mmask8>(six & (0xff << c));
      const __mmask8 below = static_cast<__mmask8>(six & (0xff << (c + 1)));
      const __m512d d = _mm512_maskz_loadu_pd(lower, v + col_ptr[c0 + c] - c);
      const __m512d db = _mm512_maskz_mov_pd(below, d);
      for (int q = 0; q < K; ++q) {
        yd[q] = _mm512_fmadd_pd(d, xb[q][c], yd[q]);
        s[q][c] = _mm512_fmadd_pd(db, xv[q], s[q][c]);
      }
    }
    const PairColumns pc = pair_columns(col_ptr, rows, v, i);
    const double* const* vc = pc.col;
    for (int b = 0; b < pc.count; ++b) {
      const int r0 = pc.row[6 * b];
      const int e = 6 * b;
      __m512d xj[K], yj[K];
      for (int q = 0; q < K; ++q) {
        xj[q] = _mm512_maskz_loadu_pd(six, x + static_cast<size_t>(q) * n + r0);
        yj[q] = _mm512_maskz_loadu_pd(six, y + static_cast<size_t>(q) * ld + r0 - off);
      }
      for (int c = 0; c < 6; ++c) {
        const __m512d bc = _mm512_maskz_loadu_pd(six, vc[c] + e);
        for (int q = 0; q < K; ++q) {
          yj[q] = _mm512_fmadd_pd(bc, xb[q][c], yj[q]);
          s[q][c] = _mm512_fmadd_pd(bc, xj[q], s[q][c]);
        }
      }
      for (int q = 0; q < K; ++q) _mm512_mask_storeu_pd(y + static_cast<size_t>(q) * ld + r0 - off, six, yj[q]);
    }
    for (int q = 0; q < K; ++q) {
      alignas(64) double d[8];
      _mm512_store_pd(d, yd[q]);
      double* yq = y + static_cast<size_t>(q) * ld + c0 - off;
      for (int c = 0; c < 6; ++c) {
        alignas(64) double t[8];
        _mm512_store_pd(t, s[q][c]);
        yq[c] += d[c] + (((t[0] + t[1]) + (t[2] + t[3])) + (t[4] + t[5]));
      }
    }
  }
}

}  // namespace avx512
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

bool avx512_supported() {
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}

bool avx2_supported() { return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"); }
#else
bool avx2_supported() { return false; }
bool avx512_supported() { return false; }
#endif

#if defined(__x86_64__)
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
namespace avx512 {

// The split product's half made of the pair terms (SymBlockMatrix::PairTerms) for the particles
// [i0, i1): the diagonal block from its compact copy d (21 values a particle), then each term of
// particle i adds b_ij x_j to y_i and b_ij^T x_i to y_j. A particle's six values (u, w) sit in
// lanes 0-5 of an AVX-512 vector, and a term, one cache line, is loaded whole and spread by
// permutes into the lane-wise coefficients of
//   b x = C1 x + C2 (n.u, n.u, n.u, n.w, n.w, n.w) + C3 (n x w, n x u),
// C1 = (ya, ya, ya, yc, yc, yc), C2 = ((xa - ya) n, -yc n), C3 = (yb21, yb21, yb21, -yb12, ...)
// (for b^T: yb12 and yb21 swapped). Each particle's sums run in a fixed order, so the result is
// the same for any range of particles. With AVX-512 only: per lane the work is about twice that
// of a stored block, for a quarter of the bytes.
struct Coefficients {
  __m512d nd, ny, nz, k1, k2;  // n twice, n rotated yzx and zxy, C1, C2
};
// acc + b v, with k3 the coefficients of the cross part.
LFDEM_AVX512 inline __m512d apply(const Coefficients& c, __m512d k3, __m512d v, __m512d acc, __m512i rot1,
                                  __m512i rot2, __m512i zxy, __m512i yzx) {
  const __m512d p = _mm512_mul_pd(c.nd, v);
  const __m512d dots = _mm512_add_pd(_mm512_add_pd(p, _mm512_permutexvar_pd(rot1, p)), _mm512_permutexvar_pd(rot2, p));
  const __m512d cross =
      _mm512_fmsub_pd(c.ny, _mm512_permutexvar_pd(zxy, v), _mm512_mul_pd(c.nz, _mm512_permutexvar_pd(yzx, v)));
  __m512d r = _mm512_fmadd_pd(c.k1, v, acc);
  r = _mm512_fmadd_pd(c.k2, dots, r);
  return _mm512_fmadd_pd(k3, cross, r);
}

template <int K>
LFDEM_AVX512 void multiply_terms(int n, const double* d, const int* start, const int* partner,
                                 const SymBlockMatrix::PairTerms* terms, const double* x, double* y,
                                 int i0, int i1, int off, int ld) {
  constexpr __mmask8 six = 0x3f;
  // Lane sources, lane 0 last (_mm512_set_epi64 order). Term lanes: xa ya yb12 yb21 yc n0 n1 n2.
  const __m512i ndup = _mm512_set_epi64(0, 0, 7, 6, 5, 7, 6, 5);
  const __m512i nyzx = _mm512_set_epi64(0, 0, 5, 7, 6, 5, 7, 6);
  const __m512i nzxy = _mm512_set_epi64(0, 0, 6, 5, 7, 6, 5, 7);
  const __m512i c1 = _mm512_set_epi64(0, 0, 4, 4, 4, 1, 1, 1);
  const __m512i c3 = _mm512_set_epi64(0, 0, 2, 2, 2, 3, 3, 3);
  const __m512i c3t = _mm512_set_epi64(0, 0, 3, 3, 3, 2, 2, 2);
  const __m512i rot1 = _mm512_set_epi64(0, 0, 3, 5, 4, 0, 2, 1);
  const __m512i rot2 = _mm512_set_epi64(0, 0, 4, 3, 5, 1, 0, 2);
  const __m512i zxy = _mm512_set_epi64(0, 0, 1, 0, 2, 4, 3, 5);  // the other group, z x y
  const __m512i yzx = _mm512_set_epi64(0, 0, 0, 2, 1, 3, 5, 4);  // the other group, y z x
  const __m512i first = _mm512_setzero_si512();
  const __m512d zero = _mm512_setzero_pd();
  zero_rows<K>(y, n - off, ld);
  for (int i = i0; i < i1; ++i) {
    const int c0 = 6 * i;
    double xi[K][6], yi[K][6];
    const double* di = d + static_cast<size_t>(21) * i;
    diagonal_product<K, true>(n, [&](int c) { return di + kDiagColumn[c]; }, x, i, xi, yi);
    __m512d xv[K], acc[K];
    for (int q = 0; q < K; ++q) {
      xv[q] = _mm512_maskz_loadu_pd(six, xi[q]);
      acc[q] = zero;
    }
    for (int k = start[i]; k < start[i + 1]; ++k) {
      const __m512d t = _mm512_load_pd(&terms[k]);
      const __m512d nd = _mm512_permutexvar_pd(ndup, t);
      const __m512d ny = _mm512_permutexvar_pd(nyzx, t);
      const __m512d nz = _mm512_permutexvar_pd(nzxy, t);
      const __m512d k1 = _mm512_permutexvar_pd(c1, t);
      // ((xa - ya) n, -yc n)
      const __m512d k2 = _mm512_mul_pd(_mm512_sub_pd(_mm512_maskz_permutexvar_pd(0x07, first, t), k1), nd);
      const __m512d e3 = _mm512_permutexvar_pd(c3, t), e3t = _mm512_permutexvar_pd(c3t, t);
      const __m512d k3 = _mm512_mask_sub_pd(e3, 0x38, zero, e3);
      const __m512d k3t = _mm512_mask_sub_pd(e3t, 0x38, zero, e3t);
      const Coefficients co{nd, ny, nz, k1, k2};
      const int r0 = 6 * partner[k];
      for (int q = 0; q < K; ++q) {
        double* yj = y + static_cast<size_t>(q) * ld + r0 - off;
        const __m512d xj = _mm512_maskz_loadu_pd(six, x + static_cast<size_t>(q) * n + r0);
        acc[q] = apply(co, k3, xj, acc[q], rot1, rot2, zxy, yzx);
        _mm512_mask_storeu_pd(yj, six, apply(co, k3t, xv[q], _mm512_maskz_loadu_pd(six, yj), rot1, rot2, zxy, yzx));
      }
    }
    for (int q = 0; q < K; ++q) {
      double* yq = y + static_cast<size_t>(q) * ld + c0 - off;
      const __m512d sum = _mm512_add_pd(_mm512_maskz_loadu_pd(six, yi[q]), acc[q]);
      _mm512_mask_storeu_pd(yq, six, _mm512_add_pd(_mm512_maskz_loadu_pd(six, yq), sum));
    }
  }
}

}  // namespace avx512
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#endif

// The pair terms' arrays, when the product reads them (else the stored blocks serve).
struct TermsView {
  bool on = false;
  const double* diag = nullptr;
  const int* start = nullptr;
  const int* partner = nullptr;
  const SymBlockMatrix::PairTerms* terms = nullptr;
};

template <int K>
void multiply_split(int n, int split, const int* cp, const int* ri, const double* v,
                    const double* x, double* y, ThreadTeam* team, std::vector<double>& work,
                    int vector, const TermsView& tv) {
  const int rest = n - split;
  work.resize(static_cast<size_t>(rest) * K);
  auto half = [&](double* out, int i0, int i1, int off, int ld) {
#if defined(__x86_64__)
    if (tv.on) return avx512::multiply_terms<K>(n, tv.diag, tv.start, tv.partner, tv.terms, x, out, i0, i1, off, ld);
#endif
#if defined(__x86_64__)
    if (vector == 2) return avx512::multiply_blocks<K>(n, cp, ri, v, x, out, i0, i1, off, ld);
    if (vector == 1) return avx2::multiply_blocks<K>(n, cp, ri, v, x, out, i0, i1, off, ld);
#endif
    multiply_blocks<K>(n, cp, ri, v, x, out, i0, i1, off, ld);
  };
  auto part = [&](int b) {
    if (b == 0) half(y, 0, split / 6, 0, n);
    else half(work.data(), split / 6, n / 6, split, rest);
  };
  run_tasks(team, 2, part);
  for (int q = 0; q < K; ++q) {
    double* yq = y + static_cast<size_t>(q) * n + split;
    const double* wq = work.data() + static_cast<size_t>(q) * rest;
    for (int r = 0; r < rest; ++r) yq[r] += wq[r];
  }
}

}  // namespace

int SymBlockMatrix::widest_vector_product() { return avx512_supported() ? 2 : avx2_supported() ? 1 : 0; }

void SymBlockMatrix::multiply(const double* x, double* y, int k) const {
  const int n = dimension();
  const int* cp = col_ptr_.data();
  const int* ri = row_idx_.data();
  const double* v = values().data();
  switch (k) {
    case 1: return multiply_lower<1>(n, cp, ri, v, x, y);
    case 2: return multiply_lower<2>(n, cp, ri, v, x, y);
    case 3: return multiply_lower<3>(n, cp, ri, v, x, y);
    case 4: return multiply_lower<4>(n, cp, ri, v, x, y);
    default:
      for (int q = 0; q < k; ++q)
        multiply_lower<1>(n, cp, ri, v, x + static_cast<size_t>(q) * n, y + static_cast<size_t>(q) * n);
  }
}

void SymBlockMatrix::multiply(const double* x, double* y, int k, ThreadTeam* team,
                              std::vector<double>& work) const {
  const int n = dimension();
  const int* cp = col_ptr_.data();
  const int* ri = row_idx_.data();
  const bool terms = terms_closed_ && vector_product_ == 2;
  const double* v = terms ? values_.data() : values().data();
  TermsView tv;
  if (terms) tv = {true, diag_.data(), term_start_.data(), term_j_.data(), terms_.data()};
  switch (k) {
    case 1: return multiply_split<1>(n, split_col_, cp, ri, v, x, y, team, work, vector_product_, tv);
    case 2: return multiply_split<2>(n, split_col_, cp, ri, v, x, y, team, work, vector_product_, tv);
    case 3: return multiply_split<3>(n, split_col_, cp, ri, v, x, y, team, work, vector_product_, tv);
    case 4: return multiply_split<4>(n, split_col_, cp, ri, v, x, y, team, work, vector_product_, tv);
    default:
      for (int q = 0; q < k; ++q)
        multiply_split<1>(n, split_col_, cp, ri, v, x + static_cast<size_t>(q) * n,
                          y + static_cast<size_t>(q) * n, team, work, vector_product_, tv);
  }
}

Eigen::MatrixXd SymBlockMatrix::to_dense() const {
  const int n = dimension();
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
  for (int c = 0; c < n; ++c)
    for (int p = col_ptr_[c]; p < col_ptr_[c + 1]; ++p) {
      m(row_idx_[p], c) = values()[p];
      m(c, row_idx_[p]) = values()[p];
    }
  return m;
}

}  // namespace lfdem::detail
