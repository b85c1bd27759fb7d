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
  void set_zero();
  // Adds the lower triangle of a symmetric diagonal block for particle i.
  void add_diagonal(int i, const Mat6& b);
  // Adds a diagonal value (row = column = k).
  void add_diagonal_entry(int k, double v);
  // Adds the block with rows of particle i and columns of particle j of pair slot k.
  void add_pair_block(int slot, const Mat6& b_ij);

  int dimension() const { return 6 * particles_; }
  const std::vector<int>& column_pointers() const { return col_ptr_; }
  const std::vector<int>& row_indices() const { return row_idx_; }
  const std::vector<double>& values() const { return values_; }
  // Y = M X for k columns (column-major, leading dimension dimension(); Y is overwritten),
  // reading the stored triangle once for all columns. k in 1..4.
  void multiply(const double* x, double* y, int k = 1) const;
  // The same product in two halves of the columns, the second writing its rows into work, added
  // to Y afterwards; the halves run on the team's members when team is given. The result is
  // the same with or without the team, for any team size (it may differ from the one-pass
  // product above in the last bits). k in 1..4.
  void multiply(const double* x, double* y, int k, ThreadTeam* team, std::vector<double>& work) const;
  // The split product's pair blocks in vector lanes: 0 the portable loop, 1 AVX2 and FMA, 2
  // AVX-512 (the default is the widest the CPU has). Each is the product to rounding, and each
  // gives the same result for every team size; tests compare them.
  static int widest_vector_product();
  void set_vector_product(int lanes) { vector_product_ = std::min(lanes, widest_vector_product()); }
  int vector_product() const { return vector_product_; }
  Eigen::MatrixXd to_dense() const;  // full symmetric matrix, for tests and the dense solver

 private:
  int particles_ = 0;
  std::vector<int> col_ptr_, row_idx_;
  std::vector<double> values_;
  std::vector<int> slot_col_;   // particle i of each pair slot
  std::vector<int> slot_rank_;  // rank of j among the neighbours of i
  int split_col_ = 0;           // first column of the split product's second half
  int vector_product_ = widest_vector_product();
};

}  // namespace lfdem::detail
