#pragma once
// GRU layer with Keras semantics for reset_after = True (the TensorFlow 2 default, "CuDNN
// compatible"). Weights W (inputs x 3u), U (u x 3u), input bias b (3u) and recurrent bias
// b_r (3u) (Keras stores both as one 2 x 3u bias), column blocks in Keras's order z, r, h:
//   x' = x_t W + b,  h' = h_{t-1} U + b_r
//   z = rec(x'_z + h'_z), r = rec(x'_r + h'_r)
//   n = act(x'_h + r * h'_h)                       (reset applied after the matrix product)
//   h_t = z * h_{t-1} + (1 - z) * n
// reset_after = False (Keras 1's variant) is a different function and is not implemented.
// Same performance design as the LSTM: one GEMM for x W + b of all steps, then a GEMV per step.

#include <Eigen/Core>
#include <algorithm>
#include <concepts>
#include <span>
#include <string>

#include "mbk/core/error.hpp"
#include "mbk/nn/activation.hpp"
#include "mbk/nn/layer_common.hpp"
#include "mbk/nn/recurrent_workspace.hpp"
#include "mbk/nn/sequence_batch.hpp"

namespace mbk::nn {

template <std::floating_point T>
struct gru {
  using scalar_type = T;

  std::string name;                ///< for messages (the Keras layer name)
  row_matrix<T> kernel;            ///< inputs x 3 units, column blocks z, r, h
  row_matrix<T> recurrent_kernel;  ///< units x 3 units, column blocks z, r, h
  row_vector<T> bias;              ///< 3 units: input bias (row 0 of Keras's 2 x 3u bias)
  row_vector<T> recurrent_bias;    ///< 3 units: recurrent bias (row 1 of Keras's bias)
  activation act = activation::tanh;
  activation recurrent_act = activation::sigmoid;
  bool return_sequences = true;

  [[nodiscard]] index_t input_size() const noexcept { return kernel.rows(); }
  [[nodiscard]] index_t units() const noexcept { return recurrent_kernel.rows(); }
  [[nodiscard]] index_t output_size() const noexcept { return units(); }

  /// Throws mbk::invalid_argument when the weights do not fit together.
  void validate() const {
    const index_t u = units();
    MBK_EXPECTS(u > 0, name + ".recurrent_kernel rows", u, "expected >= 1 unit");
    MBK_EXPECTS(kernel.rows() > 0, name + ".kernel rows", kernel.rows(), "expected >= 1 input");
    detail::expect_shape(name, "kernel", kernel.rows(), kernel.cols(), kernel.rows(), 3 * u, "inputs x 3 units");
    detail::expect_shape(name, "recurrent_kernel", recurrent_kernel.rows(), recurrent_kernel.cols(), u, 3 * u,
                         "units x 3 units");
    detail::expect_shape(name, "bias", bias.rows(), bias.cols(), 1, 3 * u, "1 x 3 units");
    detail::expect_shape(name, "recurrent_bias", recurrent_bias.rows(), recurrent_bias.cols(), 1, 3 * u,
                         "1 x 3 units");
  }

  /// Runs the layer over every sequence of `in`. `state` == nullptr: zero initial state;
  /// otherwise *state (batch x units) is the initial h and receives the final one.
  void forward(const sequence_batch<T>& in, sequence_batch<T>& out, recurrent_workspace<T>& ws,
               row_matrix<T>* state = nullptr) const {
    prepare(in, out, ws, state);
    run_recurrence(in.batch(), in.steps(), ws, out);
    if (state) *state = Eigen::Map<const row_matrix<T>>(ws.state.data(), in.batch(), units());
  }

  /// Before the time loop: sizes the buffers, projects the inputs of every step (one GEMM) and
  /// sets the initial state.
  void prepare(const sequence_batch<T>& in, sequence_batch<T>& out, recurrent_workspace<T>& ws,
               const row_matrix<T>* state = nullptr) const {
    MBK_EXPECTS(in.features() == input_size(), name + " input features", in.features(),
                "expected the layer's input size " + std::to_string(input_size()));
    const index_t u = units(), batch = in.batch();
    ws.project_inputs(in, kernel, bias, batch * u, 3 * u);
    Eigen::Map<row_matrix<T>> h(ws.state.data(), batch, u);
    if (state) {
      MBK_EXPECTS(state->rows() == batch && state->cols() == u, name + " initial state shape",
                  std::to_string(state->rows()) + " x " + std::to_string(state->cols()),
                  "expected batch x units = " + std::to_string(batch) + " x " + std::to_string(u));
      h = *state;
    } else {
      h.setZero();
    }
    out.resize(batch, return_sequences ? in.steps() : 1, u);
  }

  /// The time loop, after prepare(): ws.gates is consumed, ws.state ends as the final h, out
  /// receives h. Allocates nothing.
  void run_recurrence(index_t batch, index_t steps, recurrent_workspace<T>& ws, sequence_batch<T>& out) const {
    using array_map = Eigen::Map<Eigen::Array<T, 1, Eigen::Dynamic>>;
    const index_t u = units();
    Eigen::Map<row_vector<T>> hp(ws.step.data(), 3 * u);
    for (index_t b = 0; b < batch; ++b) {
      Eigen::Map<row_vector<T>> h(ws.state.data() + b * u, u);
      for (index_t t = 0; t < steps; ++t) {
        T* x = ws.gates.data() + (b * steps + t) * 3 * u;
        hp = recurrent_bias;
        hp.noalias() += h * recurrent_kernel;  // h' = h U + b_r
        array_map xzr(x, 2 * u), xh(x + 2 * u, u);
        xzr += hp.array().head(2 * u);
        apply_activation(recurrent_act, std::span<T>(x, static_cast<std::size_t>(2 * u)));  // z, r
        const array_map z(x, u), r(x + u, u);
        xh += r * hp.array().tail(u);
        apply_activation(act, std::span<T>(x + 2 * u, static_cast<std::size_t>(u)));  // n
        h.array() = z * h.array() + (T(1) - z) * xh;
        if (return_sequences) detail::store_step<T>(h.data(), out, b, t);
      }
      if (!return_sequences) detail::store_step<T>(h.data(), out, b, 0);
    }
  }

  /// The same layer with weights converted to U.
  template <std::floating_point U>
  [[nodiscard]] gru<U> cast() const {
    return {name,
            kernel.template cast<U>(),
            recurrent_kernel.template cast<U>(),
            bias.template cast<U>(),
            recurrent_bias.template cast<U>(),
            act,
            recurrent_act,
            return_sequences};
  }
};

}  // namespace mbk::nn
