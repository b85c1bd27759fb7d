// BlockRescaling (block_rescaling.hpp): per-particle 6x6 Cholesky factors and triangular
// products on packed lower triangles.
#include "block_rescaling.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace lfdem::detail {
namespace {

constexpr int idx(int r, int c) { return r * (r + 1) / 2 + c; }

// f(part, first, last) for the two halves of the particles, [0, N/2) and [N/2, N).
template <class F>
void on_halves(ThreadTeam* team, int particles, F&& f) {
  const int mid = particles / 2;
  run_tasks(team, 2, [&](int part) { part == 0 ? f(0, 0, mid) : f(1, mid, particles); });
}

// inv = c^-1 for a packed lower-triangular c with positive diagonal (inv packed lower too).
void lower_inverse(const double* c, double* inv) {
  for (int col = 0; col < 6; ++col) {
    inv[idx(col, col)] = 1.0 / c[idx(col, col)];
    for (int r = col + 1; r < 6; ++r) {
      double s = 0;
      for (int k = col; k < r; ++k) s += c[idx(r, k)] * inv[idx(k, col)];
      inv[idx(r, col)] = -s / c[idx(r, r)];
    }
  }
}

// The lower-triangular Cholesky factor c (packed) of a symmetric positive definite 6x6 block;
// false if a pivot is not positive.
bool cholesky(const SymBlockMatrix::Mat6& a, double* c) {
  for (int j = 0; j < 6; ++j) {
    double d = a(j, j);
    for (int k = 0; k < j; ++k) d -= c[idx(j, k)] * c[idx(j, k)];
    if (!(d > 0)) return false;
    const double l = std::sqrt(d);
    c[idx(j, j)] = l;
    for (int i = j + 1; i < 6; ++i) {
      double s = a(i, j);
      for (int k = 0; k < j; ++k) s -= c[idx(i, k)] * c[idx(j, k)];
      c[idx(i, j)] = s / l;
    }
  }
  return true;
}

}  // namespace

void BlockRescaling::set_factorised(const SymBlockMatrix& a0, ThreadTeam* team) {
  particles_ = a0.dimension() / 6;
  c0_.resize(static_cast<size_t>(kPacked) * particles_);
  a0_.resize(c0_.size());
  t_.resize(c0_.size());
  on_halves(team, particles_, [&](int, int first, int last) {
    double c[kPacked];
    for (int i = first; i < last; ++i) {
      const SymBlockMatrix::Mat6 b = a0.diagonal_block(i);
      float* a = a0_.data() + static_cast<size_t>(kPacked) * i;
      for (int r = 0; r < 6; ++r)
        for (int col = 0; col <= r; ++col) a[idx(r, col)] = static_cast<float>(b(r, col));
      const bool ok = cholesky(b, c);
      float* c0 = c0_.data() + static_cast<size_t>(kPacked) * i;
      for (int k = 0; k < kPacked; ++k) c0[k] = ok ? static_cast<float>(c[k]) : 0.0f;
    }
  });
  ready_ = false;
}

void BlockRescaling::set_current(const SymBlockMatrix& a, ThreadTeam* team) {
  ready_ = false;
  for (auto& p : part_rescaled_) p.list.clear();
  if (a.dimension() != 6 * particles_ || particles_ == 0) return;
  const double tau = kMinChange;
  on_halves(team, particles_, [&](int part, int first, int last) {
    std::vector<int>& list = part_rescaled_[part].list;
    double c[kPacked], inv[kPacked];
    for (int i = first; i < last; ++i) {
      const float* c0 = c0_.data() + static_cast<size_t>(kPacked) * i;
      const float* a0 = a0_.data() + static_cast<size_t>(kPacked) * i;
      float* t = t_.data() + static_cast<size_t>(kPacked) * i;
      if (!(c0[0] > 0)) continue;
      const SymBlockMatrix::Mat6 b = a.diagonal_block(i);
      double change = 0, size = 0;
      for (int r = 0; r < 6; ++r)
        for (int col = 0; col <= r; ++col) {
          change = std::max(change, std::abs(b(r, col) - static_cast<double>(a0[idx(r, col)])));
          size = std::max(size, std::abs(static_cast<double>(a0[idx(r, col)])));
        }
      if (!(change > tau * size)) continue;
      if (!cholesky(b, c)) continue;
      lower_inverse(c, inv);
      for (int r = 0; r < 6; ++r)
        for (int col = 0; col <= r; ++col) {
          double s = 0;
          for (int k = col; k <= r; ++k) s += static_cast<double>(c0[idx(r, k)]) * inv[idx(k, col)];
          t[idx(r, col)] = static_cast<float>(s);
        }
      list.push_back(i);
    }
  });
  ready_ = true;
}

std::vector<int> BlockRescaling::rescaled() const {
  std::vector<int> all = part_rescaled_[0].list;
  all.insert(all.end(), part_rescaled_[1].list.begin(), part_rescaled_[1].list.end());
  return all;
}

void BlockRescaling::apply(int k, const double* const* r, double* const* out, ThreadTeam* team) const {
  on_halves(team, particles_, [&](int part, int first, int last) {
    for (int q = 0; q < k; ++q) {
      std::memcpy(out[q] + 6 * static_cast<size_t>(first), r[q] + 6 * static_cast<size_t>(first),
                  sizeof(double) * 6 * static_cast<size_t>(last - first));
      for (int i : part_rescaled_[part].list) {
        const float* t = t_.data() + static_cast<size_t>(kPacked) * i;
        const double* v = r[q] + 6 * static_cast<size_t>(i);
        double* o = out[q] + 6 * static_cast<size_t>(i);
        for (int row = 0; row < 6; ++row) {
          double s = 0;
          for (int col = 0; col <= row; ++col) s += t[idx(row, col)] * v[col];
          o[row] = s;
        }
      }
    }
  });
}

void BlockRescaling::apply_transpose(int k, double* const* z, ThreadTeam* team) const {
  on_halves(team, particles_, [&](int part, int, int) {
    for (int q = 0; q < k; ++q)
      for (int i : part_rescaled_[part].list) {
        const float* t = t_.data() + static_cast<size_t>(kPacked) * i;
        double* v = z[q] + 6 * static_cast<size_t>(i);
        double o[6] = {0, 0, 0, 0, 0, 0};
        for (int row = 0; row < 6; ++row)
          for (int col = 0; col <= row; ++col) o[col] += t[idx(row, col)] * v[row];
        for (int c = 0; c < 6; ++c) v[c] = o[c];
      }
  });
}

}  // namespace lfdem::detail
