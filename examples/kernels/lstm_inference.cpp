// LSTM inference with Keras semantics (mbk/nn/lstm.hpp): a one-unit layer run over a sequence
// matches the gate equations written out by hand, and a sequence processed in two chunks (the
// final state of the first fed to the second) gives the same outputs as in one piece.
#include <cmath>
#include <cstdio>

#include "mbk/nn/lstm.hpp"

int main() {
  mbk::nn::lstm<double> layer;
  layer.kernel = mbk::nn::row_matrix<double>{{0.5, -0.3, 0.8, 0.2}};  // column blocks i, f, c, o
  layer.recurrent_kernel = mbk::nn::row_matrix<double>{{0.1, 0.4, -0.6, 0.3}};
  layer.bias = mbk::nn::row_vector<double>{{0.0, 1.0, 0.1, -0.2}};
  layer.validate();
  const mbk::index_t steps = 10;
  mbk::nn::sequence_batch<double> in(1, steps, 1), out, first, second;
  for (mbk::index_t t = 0; t < steps; ++t) in(0, t, 0) = std::sin(0.7 * static_cast<double>(t));
  mbk::nn::recurrent_workspace<double> ws;
  layer.forward(in, out, ws);

  const auto sigmoid = [](double z) { return 1.0 / (1.0 + std::exp(-z)); };
  double h = 0, c = 0, hand_err = 0;
  for (mbk::index_t t = 0; t < steps; ++t) {
    const auto z = [&](int k) { return in(0, t, 0) * layer.kernel(0, k) + layer.bias(k) + h * layer.recurrent_kernel(0, k); };
    c = sigmoid(z(1)) * c + sigmoid(z(0)) * std::tanh(z(2));
    h = sigmoid(z(3)) * std::tanh(c);
    hand_err = std::max(hand_err, std::abs(out(0, t, 0) - h));
  }
  mbk::nn::sequence_batch<double> head(1, 4, 1), tail(1, steps - 4, 1);
  for (mbk::index_t t = 0; t < steps; ++t) (t < 4 ? head(0, t, 0) : tail(0, t - 4, 0)) = in(0, t, 0);
  mbk::nn::lstm_state<double> state{mbk::nn::row_matrix<double>::Zero(1, 1), mbk::nn::row_matrix<double>::Zero(1, 1)};
  layer.forward(head, first, ws, &state);
  layer.forward(tail, second, ws, &state);
  const double chunk_err = std::abs(second(0, steps - 5, 0) - out(0, steps - 1, 0));
  std::printf("h_T = %.6f; |mbk - hand-written gates| = %.2e; |chunked - whole| = %.2e\n", out(0, steps - 1, 0),
              hand_err, chunk_err);
  return hand_err < 1e-14 && chunk_err < 1e-14 ? 0 : 1;
}
