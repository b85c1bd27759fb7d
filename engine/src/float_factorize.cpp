// The numeric Cholesky factorisation in single precision on CHOLMOD's supernodal structure (see
// FloatFactor::factorize in float_factor.hpp).
//
// Supernodes are taken in order (left-looking). Before supernode s is factorised, every earlier
// supernode d whose rows reach into s's columns adds its update: with the rows of d from the
// first one >= s's first column, C = L_d(rows, :) L_d(rows in s's columns, :)^T (ssyrk for the
// square top, sgemm below it), subtracted from s's block row by row through the relative
// position of each row in s. Then s's diagonal block is factorised (spotrf) and the rows below
// it solved against it (strsm). The supernodes that still owe updates wait in one list per
// supernode (the next one their rows reach), as in CHOLMOD's own supernodal factorisation.
//
// The two bins of the solve's schedule (disjoint subtrees, float_factor.hpp) are factorised
// concurrently when a team is given, the serial top after them. A bin's supernodes wait for
// targets in the top in a list of the bin's own; a top supernode takes bin 0's list, then bin
// 1's, then the top's. Every list is filled in supernode order by one thread, so the order of
// the sums is fixed by the structure, and the factor is the same for any team size.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>

#include "float_factor.hpp"
#include "thread_team.hpp"

extern "C" {
// Fortran BLAS and LAPACK, single precision (the trailing arguments are the lengths of the
// character arguments, as gfortran passes them).
void ssyrk_(const char* uplo, const char* trans, const int* n, const int* k, const float* alpha,
            const float* a, const int* lda, const float* beta, float* c, const int* ldc, std::size_t,
            std::size_t);
void sgemm_(const char* transa, const char* transb, const int* m, const int* n, const int* k,
            const float* alpha, const float* a, const int* lda, const float* b, const int* ldb,
            const float* beta, float* c, const int* ldc, std::size_t, std::size_t);
void strsm_(const char* side, const char* uplo, const char* transa, const char* diag, const int* m,
            const int* n, const float* alpha, const float* a, const int* lda, float* b, const int* ldb,
            std::size_t, std::size_t, std::size_t, std::size_t);
void spotrf_(const char* uplo, const int* n, float* a, const int* lda, int* info, std::size_t);
}

namespace lfdem::detail {

namespace {

// C(i, j) = beta C(i, j) + alpha sum_k a(i, k) a(j, k) for the rows r0 <= i < r1 of C and the
// columns j <= i with j < cols (the lower trapezoid of a a^T restricted to those rows): a is
// column-major with leading dimension lda and k columns, and its first `cols` rows are also
// the j rows. Rows [r0, r1) alone are touched, so two calls on disjoint row ranges may run
// concurrently; the BLAS calls depend on r0, r1 and the shapes only.
void lower_product(const float* a, int lda, int k, int cols, int r0, int r1, float alpha,
                   float beta, float* c, int ldc) {
  if (r0 >= r1 || k <= 0) return;
  const int t1 = std::min(r1, cols);  // the end of the rows that are also columns
  if (r0 < t1) {
    if (r0 > 0) {
      const int m = r1 - r0;
      sgemm_("N", "T", &m, &r0, &k, &alpha, a + r0, &lda, a, &lda, &beta, c + r0, &ldc, 1, 1);
    }
    const int n = t1 - r0;
    ssyrk_("L", "N", &n, &k, &alpha, a + r0, &lda, &beta, c + r0 + static_cast<long>(r0) * ldc, &ldc, 1, 1);
    if (r1 > t1) {
      const int m = r1 - t1;
      sgemm_("N", "T", &m, &n, &k, &alpha, a + t1, &lda, a + r0, &lda, &beta,
             c + t1 + static_cast<long>(r0) * ldc, &ldc, 1, 1);
    }
  } else {
    const int m = r1 - r0;
    sgemm_("N", "T", &m, &cols, &k, &alpha, a + r0, &lda, a, &lda, &beta, c + r0, &ldc, 1, 1);
  }
}

// The row that splits the lower trapezoid of `rows` x `cols` (rows >= cols) into two parts of
// about equal area: the work of an update of those rows, split by rows.
int balanced_row(int rows, int cols) {
  if (rows < 2) return rows;  // nothing to split
  const double total = 0.5 * cols * static_cast<double>(cols) + static_cast<double>(rows - cols) * cols;
  const double half = 0.5 * total;
  if (half <= 0.5 * cols * static_cast<double>(cols))
    return std::clamp(static_cast<int>(std::sqrt(2 * half)), 1, rows - 1);
  return std::clamp(cols + static_cast<int>((half - 0.5 * cols * static_cast<double>(cols)) / cols), 1, rows - 1);
}

}  // namespace

bool FloatFactor::map_matrix(const cholmod_sparse& A) {
  a_map_ok_ = false;
  if (A.nrow != static_cast<std::size_t>(n_) || A.ncol != A.nrow || A.stype >= 0 || !A.packed ||
      A.itype != CHOLMOD_INT || A.xtype != CHOLMOD_REAL)
    return false;
  if (entries_ > UINT32_MAX) return false;
  std::vector<int> inverse(n_);
  for (int i = 0; i < n_; ++i) inverse[perm_[i]] = i;
  col_super_.resize(n_);
  for (int sn = 0; sn < nsuper_; ++sn)
    for (int c = super_[sn]; c < super_[sn + 1]; ++c) col_super_[c] = sn;
  const int* ap = static_cast<const int*>(A.p);
  const int* ai = static_cast<const int*>(A.i);
  a_map_nnz_ = static_cast<std::size_t>(ap[n_]);
  a_map_.resize(a_map_nnz_);
  for (int j = 0; j < n_; ++j) {
    for (int e = ap[j]; e < ap[j + 1]; ++e) {
      const int i = ai[e];
      if (i < j) return false;  // not the lower triangle
      const int a = inverse[i], b = inverse[j];
      const int col = std::min(a, b), row = std::max(a, b);
      const int sn = col_super_[col];
      const int* first = s_.data() + pi_[sn];
      const int* last = s_.data() + pi_[sn + 1];
      const int* at = std::lower_bound(first, last, row);
      if (at == last || *at != row) return false;  // outside L's pattern
      const int nrow = pi_[sn + 1] - pi_[sn];
      a_map_[e] = static_cast<std::uint32_t>(px_[sn] + static_cast<long>(col - super_[sn]) * nrow +
                                             (at - first));
    }
  }
  head_.assign(nsuper_, -1);
  for (auto& h : bin_head_) h.assign(nsuper_, -1);
  next_.assign(nsuper_, -1);
  lpos_.assign(nsuper_, 0);
  for (auto& r : rel_) r.assign(n_, 0);
  in_top_.assign(nsuper_, 0);
  for (const auto& r : top_)
    for (int sn = r.first; sn < r.second; ++sn) in_top_[sn] = 1;
  a_map_ok_ = true;
  return true;
}

bool FloatFactor::wide_supernode(int sn) const {
  return static_cast<long>(super_[sn + 1] - super_[sn]) * (pi_[sn + 1] - pi_[sn]) >= kWideFactorEntries;
}

int FloatFactor::wide_top_supernodes() const {
  int count = 0;
  for (const auto& r : top_)
    for (int sn = r.first; sn < r.second; ++sn) count += wide_supernode(sn);
  return count;
}

bool FloatFactor::factorize(const cholmod_sparse& A, ThreadTeam* team) {
  ready_ = false;
  release_half();  // the half-precision copy of the last factor goes before the new one is made
  if (!a_map_ok_ || static_cast<std::size_t>(static_cast<const int*>(A.p)[n_]) != a_map_nnz_) {
    if (!map_matrix(A)) return false;
  }
  size_values();
  float* x = values_.data();
  std::memset(x, 0, entries_ * sizeof(float));
  const double* ax = static_cast<const double*>(A.x);
  for (std::size_t e = 0; e < a_map_nnz_; ++e) x[a_map_[e]] = static_cast<float>(ax[e]);

  std::fill(head_.begin(), head_.end(), -1);
  for (auto& h : bin_head_) std::fill(h.begin(), h.end(), -1);
  bool ok[kBins] = {true, true};
  auto bin_part = [&](int bin) {
    for (const auto& r : bins_[bin])
      for (int sn = r.first; sn < r.second && ok[bin]; ++sn)
        ok[bin] = factor_supernode(sn, bin, bin_head_[bin].data());
  };
  run_tasks(team, kBins, bin_part);
  if (!ok[0] || !ok[1]) return false;
  for (const auto& r : top_)
    for (int sn = r.first; sn < r.second; ++sn) {
      if (!(wide_supernode(sn) ? factor_wide_supernode(sn, team) : factor_supernode(sn, 0, head_.data())))
        return false;
    }
  ready_ = true;
  return true;
}

// The first of d's rows from position p on that lies at or beyond column k2.
int FloatFactor::rows_before(int d, int p, int k2) const {
  const int pdi = pi_[d], ndrow = pi_[d + 1] - pdi;
  int q = p;
  while (q < ndrow && s_[pdi + q] < k2) ++q;
  return q;
}

// Rows [r0, r1) (counted from d's row p) of supernode d's update of supernode sn, whose columns
// are d's rows [p, q): C = L_d(rows, :) L_d(rows p..q, :)^T in `update`, subtracted from sn's
// block through rel (sn's relative row of each row index).
void FloatFactor::apply_update(int sn, int d, int p, int q, int r0, int r1, const int* rel,
                               std::vector<float>& update) {
  if (r0 >= r1) return;
  const int k1 = super_[sn], nrow = pi_[sn + 1] - pi_[sn];
  const int pdi = pi_[d], ndrow = pi_[d + 1] - pdi, ndcol = super_[d + 1] - super_[d];
  const int ndrow1 = q - p, ndrow2 = ndrow - p;
  const std::size_t need = static_cast<std::size_t>(ndrow2) * ndrow1;
  if (update.size() < need) update.resize(need);
  float* c = update.data();
  lower_product(values_.data() + px_[d] + p, ndrow, ndcol, ndrow1, r0, r1, 1.0f, 0.0f, c, ndrow2);
  float* block = values_.data() + px_[sn];
  const int* drows = s_.data() + pdi + p;
  for (int j = 0; j < ndrow1; ++j) {
    float* target = block + static_cast<long>(drows[j] - k1) * nrow;
    const float* cj = c + static_cast<long>(j) * ndrow2;
    for (int i = std::max(j, r0); i < r1; ++i) target[rel[drows[i]]] -= cj[i];
  }
}

// Supernode d, done with its rows before position q, waits for the supernode of its row q (if
// any): in top_head's list when that one is in the top, else in head_.
void FloatFactor::move_on(int d, int q, int* top_head) {
  lpos_[d] = q;
  if (q >= pi_[d + 1] - pi_[d]) return;
  const int to = col_super_[s_[pi_[d] + q]];
  int* head = in_top_[to] ? top_head : head_.data();
  next_[d] = head[to];
  head[to] = d;
}

// Supernode sn: the updates of the supernodes waiting for it (a top supernode's first from
// bin 0's list, then bin 1's, then the top's own), then its diagonal block and the rows below.
// A supernode moving on to a top supernode waits in top_head's list (its bin's, or the top's),
// to a bin supernode in head_ (only its own bin's thread reads and writes those). ws: the
// workspace of the calling thread.
bool FloatFactor::factor_supernode(int sn, int ws, int* top_head) {
  const float one = 1.0f;
  int* rel = rel_[ws].data();
  std::vector<float>& update = update_[ws];
  const int k1 = super_[sn], k2 = super_[sn + 1], ncol = k2 - k1;
  const int psi = pi_[sn], nrow = pi_[sn + 1] - psi;
  const int* rows = s_.data() + psi;
  float* block = values_.data() + px_[sn];
  for (int r = 0; r < nrow; ++r) rel[rows[r]] = r;
  int* lists[kBins + 1] = {head_.data(), nullptr, nullptr};
  int nlists = 1;
  if (in_top_[sn]) {
    lists[0] = bin_head_[0].data();
    lists[1] = bin_head_[1].data();
    lists[2] = head_.data();
    nlists = 3;
  }
  for (int l = 0; l < nlists; ++l) {
    int d = lists[l][sn];
    lists[l][sn] = -1;
    while (d != -1) {
      const int after = next_[d];
      const int p = lpos_[d], q = rows_before(d, p, k2);
      apply_update(sn, d, p, q, 0, pi_[d + 1] - pi_[d] - p, rel, update);
      move_on(d, q, top_head);
      d = after;
    }
  }
  int info = 0;
  spotrf_("L", &ncol, block, &nrow, &info, 1);
  if (info != 0) return false;
  const int below = nrow - ncol;
  if (below > 0)
    strsm_("R", "L", "T", "N", &below, &ncol, &one, block, &nrow, block + ncol, &nrow, 1, 1, 1, 1);
  move_on(sn, ncol, top_head);
  return true;
}

// A wide top supernode, in two parts that two threads can take, split by rows: the same calls
// whether one thread runs both parts or two run one each, so the factor does not depend on the
// team. First the updates: the supernodes waiting for sn are listed (bin 0's, bin 1's, then the
// top's, and moved on to their next target) and each part applies, in that order, the rows of
// every update that fall in its rows of sn. Then the columns of sn in panels of kPanelColumns:
// each panel's diagonal block (spotrf), the rows below it solved against it (strsm) and the
// trailing columns of sn updated (lower_product), the last two split by rows.
bool FloatFactor::factor_wide_supernode(int sn, ThreadTeam* team) {
  float* x = values_.data();
  const int k1 = super_[sn], k2 = super_[sn + 1], ncol = k2 - k1;
  const int psi = pi_[sn], nrow = pi_[sn + 1] - psi;
  const int* rows = s_.data() + psi;
  float* block = x + px_[sn];
  int* rel = rel_[0].data();
  for (int r = 0; r < nrow; ++r) rel[rows[r]] = r;
  pending_.clear();
  int* lists[kBins + 1] = {bin_head_[0].data(), bin_head_[1].data(), head_.data()};
  for (int* list : lists) {
    int d = list[sn];
    list[sn] = -1;
    while (d != -1) {
      const int after = next_[d];
      const int p = lpos_[d], q = rows_before(d, p, k2);
      pending_.push_back({d, p, q});
      move_on(d, q, head_.data());  // d's next target is an ancestor of sn: in the top
      d = after;
    }
  }
  const int split = balanced_row(nrow, ncol), split_row = rows[split];
  auto updates = [&](int part) {
    std::vector<float>& update = update_[part];
    for (const auto& [d, p, q] : pending_) {
      const int ndrow2 = pi_[d + 1] - pi_[d] - p;
      const int* drows = s_.data() + pi_[d] + p;
      const int h = static_cast<int>(std::lower_bound(drows, drows + ndrow2, split_row) - drows);
      apply_update(sn, d, p, q, part == 0 ? 0 : h, part == 0 ? h : ndrow2, rel, update);
    }
  };
  auto both = [&](const std::function<void(int)>& f) { run_tasks(team, 2, f); };
  both(updates);
  const float one = 1.0f;
  for (int c0 = 0; c0 < ncol; c0 += kPanelColumns) {
    const int c1 = std::min(ncol, c0 + kPanelColumns), w = c1 - c0;
    float* panel = block + c0 + static_cast<long>(c0) * nrow;
    int info = 0;
    spotrf_("L", &w, panel, &nrow, &info, 1);
    if (info != 0) return false;
    const int below = nrow - c1;
    if (below <= 0) break;
    const int half = below / 2;
    both([&](int part) {
      const int r0 = part == 0 ? 0 : half, m = (part == 0 ? half : below) - r0;
      if (m > 0) strsm_("R", "L", "T", "N", &m, &w, &one, panel, &nrow, panel + w + r0, &nrow, 1, 1, 1, 1);
    });
    const int cols = ncol - c1;
    if (cols <= 0) continue;
    const int mid = balanced_row(below, cols);
    both([&](int part) {
      lower_product(panel + w, nrow, w, cols, part == 0 ? 0 : mid, part == 0 ? mid : below, -1.0f, 1.0f,
                    block + c1 + static_cast<long>(c1) * nrow, nrow);
    });
  }
  move_on(sn, ncol, head_.data());  // a top supernode's next target is in the top
  return true;
}

}  // namespace lfdem::detail
