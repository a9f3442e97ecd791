#pragma once
// LSTM layer with Keras semantics (tf.keras.layers.LSTM, any `implementation`: they compute the
// same function). For input x_t, state (h, c), weights W (inputs x 4u), U (u x 4u), b (4u), with
// the four column blocks of W, U and b in Keras's gate order i, f, c, o:
//   z_t = x_t W + b + h_{t-1} U
//   i = rec(z_i), f = rec(z_f), g = act(z_c), o = rec(z_o)     (rec: recurrent_activation)
//   c_t = f * c_{t-1} + i * g
//   h_t = o * act(c_t)
// Output: h_t of every step (return_sequences) or of the last step only.
//
// Performance design: x_t W + b for all steps of all sequences is one GEMM before the time loop
// (prepare); the time loop (run_recurrence) is then one GEMV (h U) plus element-wise work per
// step, in place on the projected gates, and allocates nothing.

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

/// State of an LSTM for a batch: h and c, each batch x units.
template <std::floating_point T>
struct lstm_state {
  row_matrix<T> h, c;
};

template <std::floating_point T>
struct lstm {
  using scalar_type = T;

  std::string name;                ///< for messages (the Keras layer name)
  row_matrix<T> kernel;            ///< inputs x 4 units, column blocks i, f, c, o
  row_matrix<T> recurrent_kernel;  ///< units x 4 units, column blocks i, f, c, o
  row_vector<T> bias;              ///< 4 units (zeros for a Keras layer with use_bias = false)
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
    detail::expect_shape(name, "kernel", kernel.rows(), kernel.cols(), kernel.rows(), 4 * u, "inputs x 4 units");
    detail::expect_shape(name, "recurrent_kernel", recurrent_kernel.rows(), recurrent_kernel.cols(), u, 4 * u,
                         "units x 4 units");
    detail::expect_shape(name, "bias", bias.rows(), bias.cols(), 1, 4 * u, "1 x 4 units");
  }

  /// Runs the layer over every sequence of `in`. `state` == nullptr: zero initial state;
  /// otherwise *state (batch x units each) is the initial state and receives the final one (so
  /// that a long sequence can be processed in chunks). `out` is resized to batch x steps x units
  /// (x 1 x units without return_sequences).
  void forward(const sequence_batch<T>& in, sequence_batch<T>& out, recurrent_workspace<T>& ws,
               lstm_state<T>* state = nullptr) const {
    prepare(in, out, ws, state);
    run_recurrence(in.batch(), in.steps(), ws, out);
    if (state) {
      const index_t u = units();
      state->h.resize(in.batch(), u);
      state->c.resize(in.batch(), u);
      for (index_t b = 0; b < in.batch(); ++b) {
        state->h.row(b) = state_h(ws, b);
        state->c.row(b) = state_c(ws, b);
      }
    }
  }

  /// Before the time loop: sizes the buffers, projects the inputs of every step (one GEMM) into
  /// ws.gates and sets the initial state.
  void prepare(const sequence_batch<T>& in, sequence_batch<T>& out, recurrent_workspace<T>& ws,
               const lstm_state<T>* state = nullptr) const {
    MBK_EXPECTS(in.features() == input_size(), name + " input features", in.features(),
                "expected the layer's input size " + std::to_string(input_size()));
    const index_t u = units(), batch = in.batch();
    ws.project_inputs(in, kernel, bias, batch * 2 * u, 0);
    if (state) {
      MBK_EXPECTS(state->h.rows() == batch && state->h.cols() == u && state->c.rows() == batch && state->c.cols() == u,
                  name + " initial state shape", std::to_string(state->h.rows()) + " x " + std::to_string(state->h.cols()),
                  "expected h and c of batch x units = " + std::to_string(batch) + " x " + std::to_string(u));
    }
    for (index_t b = 0; b < batch; ++b) {
      if (state) {
        state_h(ws, b) = state->h.row(b);
        state_c(ws, b) = state->c.row(b);
      } else {
        state_h(ws, b).setZero();
        state_c(ws, b).setZero();
      }
    }
    out.resize(batch, return_sequences ? in.steps() : 1, u);
  }

  /// The time loop, after prepare(): ws.gates is consumed (overwritten), ws.state ends as the
  /// final state, out receives h. Allocates nothing.
  void run_recurrence(index_t batch, index_t steps, recurrent_workspace<T>& ws, sequence_batch<T>& out) const {
    using array_map = Eigen::Map<Eigen::Array<T, 1, Eigen::Dynamic>>;
    const index_t u = units();
    const auto span_of = [u](T* p, index_t blocks) { return std::span<T>(p, static_cast<std::size_t>(blocks * u)); };
    for (index_t b = 0; b < batch; ++b) {
      auto h = state_h(ws, b);
      array_map c(state_c(ws, b).data(), u);
      for (index_t t = 0; t < steps; ++t) {
        T* z = ws.gates.data() + (b * steps + t) * 4 * u;
        Eigen::Map<row_vector<T>>(z, 4 * u).noalias() += h * recurrent_kernel;  // z = x W + b + h U
        apply_activation(recurrent_act, span_of(z, 2));                         // i, f
        apply_activation(act, span_of(z + 2 * u, 1));                           // g
        apply_activation(recurrent_act, span_of(z + 3 * u, 1));                 // o
        const array_map i(z, u), f(z + u, u), o(z + 3 * u, u);
        array_map g(z + 2 * u, u);
        c = f * c + i * g;
        g = c;  // g is spent: reuse its storage for act(c)
        apply_activation(act, span_of(z + 2 * u, 1));
        h.array() = o * g;
        if (return_sequences) detail::store_step<T>(h.data(), out, b, t);
      }
      if (!return_sequences) detail::store_step<T>(h.data(), out, b, 0);
    }
  }

  /// The same layer with weights converted to U.
  template <std::floating_point U>
  [[nodiscard]] lstm<U> cast() const {
    return {name,           kernel.template cast<U>(), recurrent_kernel.template cast<U>(), bias.template cast<U>(), act,
            recurrent_act, return_sequences};
  }

 private:
  [[nodiscard]] Eigen::Map<row_vector<T>> state_h(recurrent_workspace<T>& ws, index_t b) const {
    return {ws.state.data() + 2 * units() * b, units()};
  }
  [[nodiscard]] Eigen::Map<row_vector<T>> state_c(recurrent_workspace<T>& ws, index_t b) const {
    return {ws.state.data() + 2 * units() * b + units(), units()};
  }
};

}  // namespace mbk::nn
