// Asks for the cache line of value i of the column at base (one a pass reads next). The
// address may lie beyond L (past the last supernode's last column), which a prefetch ignores,
// so it is computed as an integer. The loops below ask once every 32 values (64 bytes).
LFDEM_HALF inline void prefetch(const std::uint16_t* base, long i) {
  _mm_prefetch(reinterpret_cast<const char*>(reinterpret_cast<std::uintptr_t>(base) + 2 * i), _MM_HINT_T0);
}
constexpr bool line_start(int r) { return (r & 31) == 0; }

// y_q[r] -= h[r] a_q for r in [r0, r1) (a_q: the column's scale times the multiplier); ahead:
// the column read next, or null.
template <int K>
LFDEM_HALF inline void axpy(const std::uint16_t* h, double* y0, double* y1, double a0, double a1, int r0, int r1,
                            const std::uint16_t* ahead = nullptr) {
  const Vals A0 = splat(a0), A1 = splat(a1);
  int r = r0;
  for (; r + 8 <= r1; r += 8) {
    if (ahead && line_start(r)) prefetch(ahead, r);
    const Vals l = load_half(h + r);
    store(y0 + r, fnmadd(l, A0, load(y0 + r)));
    if constexpr (K == 2) store(y1 + r, fnmadd(l, A1, load(y1 + r)));
  }
  for (; r < r1; ++r) {
    const double l = one(h[r]);
    y0[r] = std::fma(-l, a0, y0[r]);
    if constexpr (K == 2) y1[r] = std::fma(-l, a1, y1[r]);
  }
}

// s_q = sum over r in [r0, r1) of h[r] y_q[r] (unscaled); ahead as in axpy.
template <int K>
LFDEM_HALF inline void dot(const std::uint16_t* h, const double* y0, const double* y1, int r0, int r1, double* s,
                           const std::uint16_t* ahead = nullptr) {
  Acc S0 = acc_zero(), S1 = acc_zero();
  int r = r0;
  for (; r + 8 <= r1; r += 8) {
    if (ahead && line_start(r)) prefetch(ahead, r);
    const Vals l = load_half(h + r);
    S0 = accumulate(l, load(y0 + r), S0);
    if constexpr (K == 2) S1 = accumulate(l, load(y1 + r), S1);
  }
  double s0 = total(S0), s1 = K == 2 ? total(S1) : 0.0;
  for (; r < r1; ++r) {
    const double l = one(h[r]);
    s0 = std::fma(l, y0[r], s0);
    if constexpr (K == 2) s1 = std::fma(l, y1[r], s1);
  }
  s[0] = s0;
  s[1] = s1;
}

// s + la m[0] + lb m[1] + ld m[2] + le m[3] as four fused steps in that order, in vector lanes
// or for one row (the scalar tails), so that a row's sum is the same whichever code takes it.
LFDEM_HALF inline Vals four_steps(Vals s, Vals la, Vals lb, Vals ld, Vals le, const Vals* m) {
  s = fmadd(la, m[0], s);
  s = fmadd(lb, m[1], s);
  s = fmadd(ld, m[2], s);
  return fmadd(le, m[3], s);
}
LFDEM_HALF inline double four_steps(double s, double la, double lb, double ld, double le, const double* m) {
  s = std::fma(la, m[0], s);
  s = std::fma(lb, m[1], s);
  s = std::fma(ld, m[2], s);
  return std::fma(le, m[3], s);
}

// Forward, four columns a, b, d, e (multipliers u, w already scaled): t_q[r] += the four
// products for r in [lo, hi).
template <int K>
LFDEM_HALF inline void four_forward(const std::uint16_t* a, const std::uint16_t* b, const std::uint16_t* d,
                                    const std::uint16_t* e, const double* u, const double* w,
                                    double* t0, double* t1, int lo, int hi) {
  Vals U[4], W[4];
  for (int j = 0; j < 4; ++j) {
    U[j] = splat(u[j]);
    W[j] = splat(w[j]);
  }
  int r = lo;
  const long stride = b - a;  // the four columns are consecutive; the next four follow
  for (; r + 8 <= hi; r += 8) {
    if (line_start(r))
      for (int j = 1; j <= 4; ++j) prefetch(e, r + j * stride);
    const Vals la = load_half(a + r), lb = load_half(b + r), ld = load_half(d + r), le = load_half(e + r);
    store(t0 + r, four_steps(load(t0 + r), la, lb, ld, le, U));
    if constexpr (K == 2) store(t1 + r, four_steps(load(t1 + r), la, lb, ld, le, W));
  }
  for (; r < hi; ++r) {
    const double la = one(a[r]), lb = one(b[r]), ld = one(d[r]), le = one(e[r]);
    t0[r] = four_steps(t0[r], la, lb, ld, le, u);
    if constexpr (K == 2) t1[r] = four_steps(t1[r], la, lb, ld, le, w);
  }
}

// Backward, four columns: s[c] and z[c] = sum over r in [0, m) of column c times t_q (unscaled).
template <int K>
LFDEM_HALF inline void four_backward(const std::uint16_t* a, const std::uint16_t* b, const std::uint16_t* d,
                                     const std::uint16_t* e, const double* t0, const double* t1, int m,
                                     double* s, double* z) {
  Acc S[4], Z[4];
  for (int c = 0; c < 4; ++c) S[c] = Z[c] = acc_zero();
  int r = 0;
  const long stride = b - a;  // the four columns are consecutive; the next four follow
  for (; r + 8 <= m; r += 8) {
    if (line_start(r))
      for (int j = 1; j <= 4; ++j) prefetch(e, r + j * stride);
    const Vals f[4] = {load_half(a + r), load_half(b + r), load_half(d + r), load_half(e + r)};
    const Vals p = load(t0 + r);
    const Vals q = K == 2 ? load(t1 + r) : p;
    for (int c = 0; c < 4; ++c) {
      S[c] = accumulate(f[c], p, S[c]);
      if constexpr (K == 2) Z[c] = accumulate(f[c], q, Z[c]);
    }
  }
  for (int c = 0; c < 4; ++c) {
    s[c] = total(S[c]);
    z[c] = K == 2 ? total(Z[c]) : 0.0;
  }
  const std::uint16_t* col[4] = {a, b, d, e};
  for (; r < m; ++r)
    for (int c = 0; c < 4; ++c) {
      const double l = one(col[c][r]);
      s[c] = std::fma(l, t0[r], s[c]);
      if constexpr (K == 2) z[c] = std::fma(l, t1[r], z[c]);
    }
}

// out_q[r] += sign sum over the columns c in [c0, c1) of h_c[r] scale[c] v_q[c] for r in
// [lo, hi), h_c = cols + c nrow (sign +1 or -1): four columns at a time, the rest one by one,
// every column one fused step per row in column order. The forward pass's rows below a
// diagonal block (into its buffer) and a wide diagonal block's rows below a chunk (into y).
template <int K>
LFDEM_HALF inline void add_columns(const std::uint16_t* cols, int nrow, const float* scale, const double* v0,
                                   const double* v1, double sign, int c0, int c1, double* out0,
                                   double* out1, int lo, int hi) {
  int c = c0;
  for (; c + 4 <= c1; c += 4) {
    const std::uint16_t* a = cols + static_cast<long>(c) * nrow;
    double u[4], w[4];
    for (int j = 0; j < 4; ++j) {
      u[j] = sign * (v0[c + j] * scale[c + j]);
      w[j] = sign * (v1[c + j] * scale[c + j]);
    }
    four_forward<K>(a, a + nrow, a + 2 * nrow, a + 3 * nrow, u, w, out0, out1, lo, hi);
  }
  for (; c < c1; ++c)
    axpy<K>(cols + static_cast<long>(c) * nrow, out0, out1, -sign * (v0[c] * scale[c]),
            -sign * (v1[c] * scale[c]), lo, hi);
}

// emit(c, s0, s1) with s_q the unscaled sum over r in [0, m) of h_c[r] t_q[r], for the columns
// c in [c0, c1), h_c = cols + c nrow: four at a time, the rest one by one, with the same lanes
// and tail either way. The backward pass's rows below a diagonal block and a wide diagonal
// block's sums below a chunk.
template <int K, class Emit>
LFDEM_HALF inline void column_sums(const std::uint16_t* cols, int nrow, int c0, int c1, const double* t0,
                                   const double* t1, int m, Emit emit) {
  int c = c0;
  for (; c + 4 <= c1; c += 4) {
    const std::uint16_t* a = cols + static_cast<long>(c) * nrow;
    double s[4], z[4];
    four_backward<K>(a, a + nrow, a + 2 * nrow, a + 3 * nrow, t0, t1, m, s, z);
    for (int j = 0; j < 4; ++j) emit(c + j, s[j], z[j]);
  }
  for (; c < c1; ++c) {
    double s[2];
    dot<K>(cols + static_cast<long>(c) * nrow, t0, t1, 0, m, s);
    emit(c, s[0], s[1]);
  }
}

template <int K>
LFDEM_HALF void forward(const Layout& L, int first, int last, double* const* y, double* const* acc,
                        double* const* t, bool diag, int r0, int r1) {
  double* y0 = y[0];
  double* y1 = y[K - 1];
  double* t0 = t[0];
  double* t1 = t[K - 1];
  for (int sn = first; sn < last; ++sn) {
    const int k1 = L.super[sn], ncol = L.super[sn + 1] - k1;
    const int psi = L.pi[sn], nrow = L.pi[sn + 1] - psi, m = nrow - ncol;
    const std::uint16_t* block = L.h + L.px[sn];
    const float* scale = L.scale + k1;
    for (int c = 0; diag && c < ncol; ++c) {
      const std::uint16_t* col = block + static_cast<long>(c) * nrow;
      const double pivot = one(col[c]) * scale[c];
      const double v0 = y0[k1 + c] /= pivot;
      const double v1 = K == 2 ? (y1[k1 + c] /= pivot) : 0.0;
      axpy<K>(col, y0 + k1, y1 + k1, scale[c] * v0, scale[c] * v1, c + 1, ncol, c + 1 < ncol ? col + nrow : nullptr);
    }
    const int lo = r0, hi = r1 < 0 ? m : std::min(r1, m);
    if (lo >= hi) continue;
    std::fill(t0 + lo, t0 + hi, 0.0);
    if constexpr (K == 2) std::fill(t1 + lo, t1 + hi, 0.0);
    add_columns<K>(block + ncol, nrow, scale, y0 + k1, y1 + k1, 1.0, 0, ncol, t0, t1, lo, hi);
    const int* rows = L.s + psi + ncol;
    const int own = L.split[sn];
    for (int r = lo; r < std::min(own, hi); ++r) {
      y0[rows[r]] -= t0[r];
      if constexpr (K == 2) y1[rows[r]] -= t1[r];
    }
    for (int r = std::max(own, lo); r < hi; ++r) {
      acc[0][rows[r]] -= t0[r];
      if constexpr (K == 2) acc[K - 1][rows[r]] -= t1[r];
    }
  }
}

template <int K>
LFDEM_HALF void backward(const Layout& L, int first, int last, double* const* y, double* const* t,
                         bool diag, int c0, int c1) {
  double* y0 = y[0];
  double* y1 = y[K - 1];
  double* t0 = t[0];
  double* t1 = t[K - 1];
  for (int sn = last - 1; sn >= first; --sn) {
    const int k1 = L.super[sn], ncol = L.super[sn + 1] - k1;
    const int psi = L.pi[sn], nrow = L.pi[sn + 1] - psi, m = nrow - ncol;
    const std::uint16_t* block = L.h + L.px[sn];
    const float* scale = L.scale + k1;
    const int cend = c1 < 0 ? ncol : std::min(c1, ncol);
    if (m > 0 && c0 < cend) {
      const int* rows = L.s + psi + ncol;
      for (int r = 0; r < m; ++r) {
        t0[r] = y0[rows[r]];
        if constexpr (K == 2) t1[r] = y1[rows[r]];
      }
      column_sums<K>(block + ncol, nrow, c0, cend, t0, t1, m, [&](int c, double s0, double s1) {
        y0[k1 + c] -= s0 * scale[c];
        if constexpr (K == 2) y1[k1 + c] -= s1 * scale[c];
      });
    }
    for (int c = ncol - 1; diag && c >= 0; --c) {
      const std::uint16_t* col = block + static_cast<long>(c) * nrow;
      double s[2];
      dot<K>(col, y0 + k1, y1 + k1, c + 1, ncol, s, c > 0 ? col - nrow : nullptr);
      const double pivot = one(col[c]) * scale[c];
      y0[k1 + c] = (y0[k1 + c] - s[0] * scale[c]) / pivot;
      if constexpr (K == 2) y1[k1 + c] = (y1[k1 + c] - s[1] * scale[c]) / pivot;
    }
  }
}

// The wide diagonal blocks' pieces (diag_rows, diag_sums below) on a compressed factor, four
// columns at a time: forward each row takes the columns' subtractions one fused step after the
// other in column order, exactly as axpy() column by column (and as the whole-block loop of
// forward()) would; backward each column's sum has the lanes and tail of dot().
template <int K>
LFDEM_HALF void diag_rows(const Layout& L, int sn, double* const* yk, int ca, int cb, int r0, int r1) {
  add_columns<K>(L.h + L.px[sn], L.pi[sn + 1] - L.pi[sn], L.scale + L.super[sn], yk[0], yk[K - 1], -1.0, ca, cb,
                 yk[0], yk[K - 1], r0, r1);
}
template <int K>
LFDEM_HALF void diag_sums(const Layout& L, int sn, double* const* yk, int c0, int c1, int r0, int r1,
                          double* const* sums) {
  const float* scale = L.scale + L.super[sn];
  column_sums<K>(L.h + L.px[sn] + r0, L.pi[sn + 1] - L.pi[sn], c0, c1, yk[0] + r0, yk[K - 1] + r0, r1 - r0,
                 [&](int c, double s0, double s1) {
                   sums[0][c] = s0 * scale[c];
                   if constexpr (K == 2) sums[1][c] = s1 * scale[c];
                 });
}

