#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace cosearch::radio {

/// Exact maximum-weight assignment of `rows` items to distinct columns (rows <= cols), by the
/// Hungarian algorithm (Kuhn-Munkres with potentials, O(rows^2 cols)). The workspace is sized
/// at construction, so solve() allocates nothing.
class AssignmentSolver {
 public:
  AssignmentSolver(std::size_t max_rows, std::size_t max_cols);
  /// `weight` is rows x cols, row-major. Writes the chosen column of every row to `out`
  /// (out.size() >= rows) and returns the total weight. Requires rows <= cols.
  double solve_max(std::span<const double> weight, std::size_t rows, std::size_t cols,
                   std::span<int> out);

 private:
  std::vector<double> u_, v_, minv_;
  std::vector<int> p_, way_;
  std::vector<char> used_;
};

}  // namespace cosearch::radio
