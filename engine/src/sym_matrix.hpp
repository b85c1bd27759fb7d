// Symmetric 6N x 6N resistance matrix with a 6x6 block pattern, stored as its lower triangle in
// compressed sparse columns (CHOLMOD's stype = -1 layout). Owns only the arrays; not
// thread-safe. The pattern is one diagonal block per particle plus one block per pair (i < j);
// it is rebuilt only when the set of pairs changes.
#pragma once

#include <Eigen/Dense>
#include <algorithm>
#include <utility>
#include <vector>

#include "thread_team.hpp"

namespace lfdem::detail {

class SymBlockMatrix {
 public:
  using Mat6 = Eigen::Matrix<double, 6, 6>;

  // pairs: (i, j) with i < j, sorted lexicographically, no duplicates.
  void set_pattern(int particles, const std::vector<std::pair<int, int>>& pairs);
  // Zeroes the matrix for the stored-blocks form: the add_* calls below write the stored
  // triangle.
  void set_zero();
  // Zeroes the matrix for the pair-terms form (PairTerms below) with `terms` pairs: add_diagonal
  // and add_diagonal_entry write a compact copy of the diagonal blocks, set_pair_terms gives each
  // pair's block by its coefficients, and close_pair_terms() ends the assembly. The split product
  // then reads these alone where it runs in AVX-512 lanes (vector_product 2; elsewhere it reads
  // the stored triangle), and the stored triangle (values(), what the factorisation reads) is
  // made from them the first time it is asked for.
  // part_split: see add_diagonal. Part 1's sums start at zero only after begin_part(1).
  void set_zero_for_terms(int terms, int part_split);
  // Called by the thread of each part before its add_diagonal calls: part 1 zeroes its sums
  // there, so that their cache lines are first written by the core that fills them.
  void begin_part(int part);
  // Adds the lower triangle of a symmetric diagonal block for particle i. In the pair-terms
  // form, two threads may assemble at once, one per part: part 1's blocks (of particles i >=
  // part_split only) are summed apart and added to part 0's by close_pair_terms(), in that
  // order, so the sums do not depend on which thread did what.
  void add_diagonal(int i, const Mat6& b, int part = 0);
  // Adds a diagonal value (row = column = k).
  void add_diagonal_entry(int k, double v);
  // Adds v[c] to the diagonal entry c of particle i's block, c = 0..5 (the same sums as six
  // add_diagonal_entry calls, without their index arithmetic).
  void add_diagonal_entries(int i, const double (&v)[6]);
  // Adds the block with rows of particle i and columns of particle j of pair slot k (stored
  // blocks form).
  void add_pair_block(int slot, const Mat6& b_ij);

  // A pair's off-diagonal block by its coefficients: b_ij = [[xa P + ya Q, yb21 [n]x],
  // [-yb12 [n]x, yc Q]] with P = n n^T, Q = I - P, [n]x the cross-product matrix, 8 values
  // instead of 36 (the diagonal blocks have the same form, with yb12 = yb21; resistance_blocks
  // makes all three with block()). The pattern's blocks of pairs without terms (the pattern
  // skin's zeros) are zero, and the product skips them.
  struct alignas(64) PairTerms {  // one cache line
    double xa, ya, yb12, yb21, yc;
    double n[3];
    Mat6 block() const;
  };
  // The terms of pair slot `slot` (i, j) as the k-th of the set_zero_for_terms count, k in (i, j)
  // order; distinct k may be set from different threads.
  void set_pair_terms(int k, int slot, const PairTerms& t);
  void close_pair_terms();
  bool has_pair_terms() const { return terms_closed_; }
  // The split product goes back to the stored blocks (tests compare the two).
  void drop_pair_terms() {
    values();
    terms_closed_ = false;
  }

  int dimension() const { return 6 * particles_; }
  const std::vector<int>& column_pointers() const { return col_ptr_; }
  const std::vector<int>& row_indices() const { return row_idx_; }
  // The stored triangle (made from the pair terms first if they are newer).
  const std::vector<double>& values() const {
    if (values_stale_) fill_values();
    return values_;
  }
  // Y = M X for k columns (column-major, leading dimension dimension(); Y is overwritten),
  // reading the stored triangle once for all columns. k in 1..4.
  void multiply(const double* x, double* y, int k = 1) const;
  // The same product in two halves of the columns, the second writing its rows into work, added
  // to Y afterwards; the halves run on the team's members when team is given. The result is
  // the same with or without the team, for any team size (it may differ from the one-pass
  // product above in the last bits). With pair terms, made of them (see PairTerms). k in 1..4.
  void multiply(const double* x, double* y, int k, ThreadTeam* team, std::vector<double>& work) const;
  // The split product's pair blocks in vector lanes: 0 the portable loop, 1 AVX2 and FMA, 2
  // AVX-512 (the default is the widest the CPU has). Each is the product to rounding, and each
  // gives the same result for every team size; tests compare them.
  static int widest_vector_product();
  void set_vector_product(int lanes) { vector_product_ = std::min(lanes, widest_vector_product()); }
  int vector_product() const { return vector_product_; }
  Eigen::MatrixXd to_dense() const;  // full symmetric matrix, for tests and the dense solver
  // Particle i's diagonal block, whole (from either form, without making the stored triangle).
  Mat6 diagonal_block(int i) const;

 private:
  int particles_ = 0;
  std::vector<int> col_ptr_, row_idx_;
  mutable std::vector<double> values_;
  std::vector<int> slot_col_;   // particle i of each pair slot
  std::vector<int> slot_rank_;  // rank of j among the neighbours of i
  int split_col_ = 0;           // first column of the split product's second half
  void fill_values() const;
  void clear_terms();
  // Column c (rows c..5) of particle i's diagonal block where the add_* calls write it: the
  // compact copy in the pair-terms form, else the stored triangle.
  double* diagonal_column(int i, int c);
  const double* diagonal_column(int i, int c) const;

  std::vector<PairTerms> terms_;
  std::vector<int> term_slot_, term_j_, term_start_;  // slot and partner of each term; first
                                                      // term of each particle
  std::vector<double> diag_;  // 21 values a particle: column c's rows c..5 in turn
  std::vector<double> diag_part_;  // part 1's sums, from particle part_split_ on
  int part_split_ = 0;
  bool terms_form_ = false;   // the add_* calls write diag_ and the terms
  bool terms_closed_ = false;
  mutable bool values_stale_ = false;  // values_ lags the terms
  int vector_product_ = widest_vector_product();
};

}  // namespace lfdem::detail
