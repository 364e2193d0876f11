#pragma once

#include <cstdint>
#include <vector>

#include "learning/nn/layers.h"
#include "learning/rng.h"

namespace cosearch::learning {

/// The shape of a 2-D map at the start of an input vector, in HWC order (row-major cells,
/// channels innermost). All zero means: no map.
struct MapShape {
  int height = 0;
  int width = 0;
  int channels = 0;

  int size() const { return height * width * channels; }
  bool empty() const { return size() == 0; }
  bool operator==(const MapShape&) const = default;
};

enum class Activation : std::uint8_t { kReLU = 0, kTanh = 1 };

/// The architecture of one network: optional 3x3 conv layers (each followed by ReLU) on
/// the map part of the input, flattened and joined with the remaining inputs, then fully
/// connected hidden layers and a linear output.
struct NetSpec {
  int input_dim = 0;               ///< whole input width, map included
  MapShape map{};                  ///< leading map part of the input (empty: none)
  std::vector<int> conv_channels{};  ///< output channels of each conv layer (needs a map)
  std::vector<int> hidden{};         ///< hidden widths, e.g. {64, 64}
  int output_dim = 1;
  Activation activation = Activation::kReLU;
  bool layer_norm = false;         ///< LayerNorm after each hidden activation
  double output_gain = 1.0;        ///< orthogonal gain of the output layer (0.01 actor, 1 critic)

  bool operator==(const NetSpec&) const = default;
};

/// A feed-forward network of NetSpec shape over batches (rows = samples). Forward takes a
/// Cache so that one const network can serve several callers; backward sets the gradients.
template <class T>
class Net {
 public:
  /// Activations of one forward pass, kept for backward (and reused between calls so that
  /// repeated calls at one batch size allocate nothing).
  struct Cache {
    std::vector<Matrix<T>> conv;    ///< conv outputs after ReLU
    std::vector<Matrix<T>> act;     ///< hidden outputs after the activation
    std::vector<Matrix<T>> norm;    ///< hidden outputs after LayerNorm (when enabled)
    std::vector<typename LayerNorm<T>::State> norm_state;
    Matrix<T> out;                  ///< the output (B, output_dim)
    // Backward workspaces, one per layer so that none changes size between calls: the
    // gradient w.r.t. each hidden layer's output (then its pre-activation), w.r.t. each
    // LayerNorm's output, each conv layer's output, and the map part of the input.
    std::vector<Matrix<T>> grad;
    std::vector<Matrix<T>> norm_grad;
    std::vector<Matrix<T>> conv_grad;
    Matrix<T> map_grad;
  };

  Net() = default;
  explicit Net(const NetSpec& spec);

  const NetSpec& spec() const { return spec_; }
  /// Orthogonal initialisation (gain sqrt 2 for ReLU hidden layers, 5/3 for tanh,
  /// spec.output_gain for the output), zero biases.
  void init(Rng& rng);
  /// Writes the output to cache.out.
  void forward(CRef<T> x, Cache& cache) const;
  /// Backward from dout (B, output_dim) given the cache of the forward on the same x; sets
  /// every parameter's grad, and writes dx when not null.
  void backward(CRef<T> x, Cache& cache, CRef<T> dout, Matrix<T>* dx = nullptr);
  /// The parameters in a fixed order (for the optimiser, clipping and checkpoints).
  ParamList<T> params();
  std::vector<const Param<T>*> params() const;
  /// Total number of scalar parameters.
  std::int64_t num_parameters() const;
  /// Multiply-adds of one forward pass for one sample.
  std::int64_t forward_macs() const;
  /// Multiply-adds of the weights-gradient and input-gradient passes for one sample
  /// (the first layer's input gradient excluded).
  std::int64_t backward_macs() const;
  /// Copies the weights from a network of the same spec (target networks).
  void copy_weights_from(const Net& other);

 private:
  NetSpec spec_;
  std::vector<Conv2d<T>> convs_;
  std::vector<Linear<T>> fcs_;       // hidden layers then the output layer
  std::vector<LayerNorm<T>> norms_;  // one per hidden layer when spec.layer_norm
  int flat_dim_ = 0;                 // inputs after the map
  int conv_out_dim_ = 0;             // H*W*C of the last conv (0 without convs)
};

/// Fills w (rows, cols) with a random orthogonal matrix scaled by gain (Saxe et al. 2014;
/// PyTorch nn.init.orthogonal_: QR of a Gaussian matrix, signs fixed by diag(R)).
template <class T>
void orthogonal_init(Matrix<T>& w, double gain, Rng& rng);

}  // namespace cosearch::learning
