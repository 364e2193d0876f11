#pragma once

// Finite-difference gradient checks for the learning tests (tiny-dnn style), in double.

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "learning/nn/tensor.h"
#include "learning/rng.h"

namespace cosearch::learning::testing {

inline MatrixD random_matrix(Eigen::Index rows, Eigen::Index cols, Rng& rng, double scale = 1.0) {
  MatrixD m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = scale * rng.normal();
  return m;
}

/// The largest relative error max|a - n| / max(1, |a|, |n|) between the analytic gradient
/// `analytic` of `loss` w.r.t. `x` and central differences with step h.
inline double max_grad_error(MatrixD& x, const MatrixD& analytic,
                             const std::function<double()>& loss, double h = 1e-6) {
  double worst = 0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double keep = x.data()[i];
    x.data()[i] = keep + h;
    const double up = loss();
    x.data()[i] = keep - h;
    const double down = loss();
    x.data()[i] = keep;
    const double numeric = (up - down) / (2 * h);
    const double a = analytic.data()[i];
    if (!std::isfinite(numeric) || !std::isfinite(a)) return std::numeric_limits<double>::infinity();
    worst = std::max(worst, std::abs(a - numeric) / std::max({1.0, std::abs(a), std::abs(numeric)}));
  }
  return worst;
}

}  // namespace cosearch::learning::testing
