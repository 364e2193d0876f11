#pragma once

#include <algorithm>
#include <cmath>

namespace cosearch::learning {

/// Running normaliser of value targets, as official MAPPO's ValueNorm (PopArt without the
/// output-layer rescaling): debiased exponential running mean and mean square with
/// beta = 0.99999, variance clamped at 1e-2.
class ValueNorm {
 public:
  explicit ValueNorm(double beta = 0.99999, double epsilon = 1e-5)
      : beta_{beta}, epsilon_{epsilon} {}

  /// Folds in one batch of targets (its mean and mean square).
  template <class Range>
  void update(const Range& values) {
    double s = 0;
    double s2 = 0;
    double n = 0;
    for (auto v : values) {
      s += static_cast<double>(v);
      s2 += static_cast<double>(v) * static_cast<double>(v);
      n += 1;
    }
    if (n == 0) return;
    mean_ = mean_ * beta_ + (s / n) * (1 - beta_);
    mean_sq_ = mean_sq_ * beta_ + (s2 / n) * (1 - beta_);
    debias_ = debias_ * beta_ + (1 - beta_);
  }
  double mean() const { return mean_ / std::max(debias_, epsilon_); }
  double var() const {
    const double m = mean();
    return std::max(mean_sq_ / std::max(debias_, epsilon_) - m * m, 1e-2);
  }
  double normalize(double x) const { return (x - mean()) / std::sqrt(var()); }
  double denormalize(double x) const { return x * std::sqrt(var()) + mean(); }

  /// The raw running state (for checkpoints).
  struct State {
    double mean = 0, mean_sq = 0, debias = 0;
  };
  State state() const { return {mean_, mean_sq_, debias_}; }
  void set_state(const State& s) {
    mean_ = s.mean;
    mean_sq_ = s.mean_sq;
    debias_ = s.debias;
  }

 private:
  double beta_;
  double epsilon_;
  double mean_ = 0;
  double mean_sq_ = 0;
  double debias_ = 0;
};

}  // namespace cosearch::learning
