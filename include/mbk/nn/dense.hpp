#pragma once
// Dense layer with Keras semantics: y = act(x W + b) on the last axis, for every step of every
// sequence. Keras's TimeDistributed(Dense) computes the same thing on a (batch, time, features)
// input; the only difference is that it requires a time axis, which `time_distributed` records
// so that sequential can reject it after a recurrent layer that returns only its last step.

#include <concepts>
#include <string>

#include "mbk/core/error.hpp"
#include "mbk/nn/activation.hpp"
#include "mbk/nn/layer_common.hpp"
#include "mbk/nn/sequence_batch.hpp"

namespace mbk::nn {

template <std::floating_point T>
struct dense {
  using scalar_type = T;

  std::string name;                ///< for messages (the Keras layer name)
  row_matrix<T> kernel;            ///< inputs x units (Keras's layout)
  row_vector<T> bias;              ///< units (zeros for a Keras layer with use_bias = false)
  activation act = activation::linear;
  bool time_distributed = false;   ///< wrapped in Keras's TimeDistributed: needs a sequence input

  [[nodiscard]] index_t input_size() const noexcept { return kernel.rows(); }
  [[nodiscard]] index_t units() const noexcept { return kernel.cols(); }
  [[nodiscard]] index_t output_size() const noexcept { return units(); }

  /// Throws mbk::invalid_argument when the weights do not fit together.
  void validate() const {
    MBK_EXPECTS(kernel.rows() > 0 && kernel.cols() > 0, name + ".kernel rows x cols",
                std::to_string(kernel.rows()) + " x " + std::to_string(kernel.cols()), "expected a non-empty matrix");
    detail::expect_shape(name, "bias", bias.rows(), bias.cols(), 1, units(), "1 x units");
  }

  /// out(b, t, :) = act(in(b, t, :) W + b). `out` is resized; in.features() must be input_size().
  void forward(const sequence_batch<T>& in, sequence_batch<T>& out) const {
    MBK_EXPECTS(in.features() == input_size(), name + " input features", in.features(),
                "expected the layer's input size " + std::to_string(input_size()));
    out.resize(in.batch(), in.steps(), units());
    affine_rows<T>(in.rows(), kernel, bias, out.rows());
    apply_activation(act, out.data());
  }

  /// The same layer with weights converted to U.
  template <std::floating_point U>
  [[nodiscard]] dense<U> cast() const {
    return {name, kernel.template cast<U>(), bias.template cast<U>(), act, time_distributed};
  }
};

}  // namespace mbk::nn
