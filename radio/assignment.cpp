#include "radio/assignment.h"

#include <algorithm>
#include <cstddef>
#include <limits>

#include "core/assert.h"

namespace cosearch::radio {

AssignmentSolver::AssignmentSolver(std::size_t max_rows, std::size_t max_cols)
    : u_(max_rows + 1),
      v_(max_cols + 1),
      minv_(max_cols + 1),
      p_(max_cols + 1),
      way_(max_cols + 1),
      used_(max_cols + 1) {}

double AssignmentSolver::solve_max(std::span<const double> weight, std::size_t rows,
                                   std::size_t cols, std::span<int> out) {
  COSEARCH_ASSERT(rows <= cols, "assignment needs rows <= cols");
  COSEARCH_ASSERT(rows + 1 <= u_.size() && cols + 1 <= v_.size(), "assignment workspace too small");
  // Minimise cost = -weight. Potentials u (rows), v (columns); p[j] = row matched to column j
  // (1-based, 0 = free); way[j] = previous column on the augmenting path (e-maxx formulation).
  constexpr double kInf = std::numeric_limits<double>::infinity();
  auto cost = [&](std::size_t i, std::size_t j) { return -weight[(i - 1) * cols + (j - 1)]; };
  std::fill(u_.begin(), u_.begin() + static_cast<std::ptrdiff_t>(rows + 1), 0.0);
  std::fill(v_.begin(), v_.begin() + static_cast<std::ptrdiff_t>(cols + 1), 0.0);
  std::fill(p_.begin(), p_.begin() + static_cast<std::ptrdiff_t>(cols + 1), 0);
  std::fill(way_.begin(), way_.begin() + static_cast<std::ptrdiff_t>(cols + 1), 0);
  for (std::size_t i = 1; i <= rows; ++i) {
    p_[0] = static_cast<int>(i);
    std::size_t j0 = 0;
    std::fill(minv_.begin(), minv_.begin() + static_cast<std::ptrdiff_t>(cols + 1), kInf);
    std::fill(used_.begin(), used_.begin() + static_cast<std::ptrdiff_t>(cols + 1), 0);
    do {
      used_[j0] = 1;
      const auto i0 = static_cast<std::size_t>(p_[j0]);
      double delta = kInf;
      std::size_t j1 = 0;
      for (std::size_t j = 1; j <= cols; ++j) {
        if (used_[j]) continue;
        const double cur = cost(i0, j) - u_[i0] - v_[j];
        if (cur < minv_[j]) {
          minv_[j] = cur;
          way_[j] = static_cast<int>(j0);
        }
        if (minv_[j] < delta) {
          delta = minv_[j];
          j1 = j;
        }
      }
      for (std::size_t j = 0; j <= cols; ++j) {
        if (used_[j]) {
          u_[static_cast<std::size_t>(p_[j])] += delta;
          v_[j] -= delta;
        } else {
          minv_[j] -= delta;
        }
      }
      j0 = j1;
    } while (p_[j0] != 0);
    do {
      const auto j1 = static_cast<std::size_t>(way_[j0]);
      p_[j0] = p_[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  double total = 0.0;
  for (std::size_t j = 1; j <= cols; ++j) {
    if (p_[j] != 0) {
      const auto i = static_cast<std::size_t>(p_[j]);
      out[i - 1] = static_cast<int>(j - 1);
      total += weight[(i - 1) * cols + (j - 1)];
    }
  }
  return total;
}

}  // namespace cosearch::radio
