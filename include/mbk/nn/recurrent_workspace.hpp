#pragma once
// Scratch memory of the recurrent layers (LSTM, GRU), kept apart from the immutable layer weights
// (Pinocchio's model / data split): the projected inputs of every step, the running state and a
// per-step buffer. The buffers only grow, so once a workspace has served the largest batch it
// will see, forward() allocates nothing, and the time loop never does.

#include <concepts>
#include <cstddef>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/nn/layer_common.hpp"
#include "mbk/nn/sequence_batch.hpp"

namespace mbk::nn {

template <std::floating_point T>
struct recurrent_workspace {
  std::vector<T> gates;  ///< (batch * steps) x (gates * units): x W + b for every step
  std::vector<T> state;  ///< batch x (state vectors * units): h (and c for an LSTM)
  std::vector<T> step;   ///< one step's recurrent projection (GRU)

  /// Sizes the buffers (state_size state values, a step buffer of step_size values) and sets
  /// gates = x W + b for every step of every sequence of `in`: one GEMM.
  void project_inputs(const sequence_batch<T>& in, const row_matrix<T>& kernel, const row_vector<T>& bias,
                      index_t state_size, index_t step_size) {
    const index_t rows = in.batch() * in.steps(), width = kernel.cols();
    reserve(rows, width, state_size, step_size);
    affine_rows<T>(in.rows(), kernel, bias, Eigen::Map<row_matrix<T>>(gates.data(), rows, width));
  }

  /// Makes room for `rows` projected steps of `gate_width` values, `state_size` state values and a
  /// step buffer of `step_size` values. Never shrinks.
  void reserve(index_t rows, index_t gate_width, index_t state_size, index_t step_size) {
    grow(gates, rows * gate_width);
    grow(state, state_size);
    grow(step, step_size);
  }

 private:
  static void grow(std::vector<T>& v, index_t n) {
    if (static_cast<std::size_t>(n) > v.size()) v.resize(static_cast<std::size_t>(n));
  }
};

}  // namespace mbk::nn
