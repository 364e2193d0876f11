#include "radio/assignment.h"

#include <algorithm>
#include <vector>

#include <gtest/gtest.h>

#include "des/random.h"

namespace cosearch::radio {
namespace {

// Best total weight over every injective map rows -> cols, by recursion.
double brute(const std::vector<double>& w, std::size_t rows, std::size_t cols, std::size_t r,
             std::vector<char>& used) {
  if (r == rows) return 0.0;
  double best = -1e300;
  for (std::size_t c = 0; c < cols; ++c) {
    if (used[c]) continue;
    used[c] = 1;
    best = std::max(best, w[r * cols + c] + brute(w, rows, cols, r + 1, used));
    used[c] = 0;
  }
  return best;
}

TEST(Assignment, HandWorkedThreeByThree) {
  // [[4,1,3],[2,0,5],[3,2,2]]: the six permutations total 5, 6, 6, 7, 9 and 11; the best is
  // r0->c0 (4) + r1->c2 (5) + r2->c1 (2) = 11.
  const std::vector<double> w = {4, 1, 3, 2, 0, 5, 3, 2, 2};
  AssignmentSolver s(3, 3);
  std::vector<int> out(3);
  EXPECT_DOUBLE_EQ(s.solve_max(w, 3, 3, out), 11.0);
  EXPECT_EQ(out, (std::vector<int>{0, 2, 1}));
}

TEST(Assignment, MatchesBruteForceOnRandomRectangularCases) {
  des::Rng rng(42);
  AssignmentSolver s(6, 7);
  for (int rep = 0; rep < 500; ++rep) {
    const std::size_t rows = 1 + rng.uniform_int(6);
    const std::size_t cols = rows + rng.uniform_int(7 - rows + 1);
    std::vector<double> w(rows * cols);
    for (double& x : w) x = rng.bernoulli(0.3) ? 0.0 : rng.uniform(0.0, 10.0);
    std::vector<int> out(rows);
    const double got = s.solve_max(w, rows, cols, out);
    std::vector<char> used(cols, 0);
    EXPECT_NEAR(got, brute(w, rows, cols, 0, used), 1e-9) << rows << "x" << cols;
    std::vector<int> sorted = out;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end());  // distinct
    double sum = 0;
    for (std::size_t r = 0; r < rows; ++r) sum += w[r * cols + static_cast<std::size_t>(out[r])];
    EXPECT_NEAR(sum, got, 1e-9);
  }
}

}  // namespace
}  // namespace cosearch::radio
