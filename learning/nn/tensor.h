#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace cosearch::learning {

/// A batch of row vectors: one sample per row (row-major, so a sample is contiguous).
template <class T>
using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
/// A read-only view of a batch (a whole matrix, a block of rows or of columns).
template <class T>
using CRef = Eigen::Ref<const Matrix<T>>;
/// Action masks: 1 = allowed, 0 = forbidden; one row per sample.
using MaskMatrix = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

using MatrixF = Matrix<float>;
using MatrixD = Matrix<double>;

/// A trainable tensor and its gradient (same shape); backward passes overwrite `grad`.
template <class T>
struct Param {
  Matrix<T> value;
  Matrix<T> grad;

  void resize(Eigen::Index rows, Eigen::Index cols) {
    value.setZero(rows, cols);
    grad.setZero(rows, cols);
  }
};

template <class T>
using ParamList = std::vector<Param<T>*>;

}  // namespace cosearch::learning
