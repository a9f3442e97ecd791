#pragma once
// sequential: a stack of mbk::nn layers (Keras's Sequential), validated once at construction so
// that predict() cannot meet a shape mismatch, plus the workspace that makes repeated predictions
// allocation-free.
//
// Shape rules checked at construction (what Keras would reject when building the model):
//  - every layer's weights fit together (layer.validate());
//  - each layer's input size is the previous layer's output size (the model's input size for
//    the first);
//  - LSTM, GRU and TimeDistributed(Dense) need a time axis, which a recurrent layer with
//    return_sequences = false removes (its output is the last step only; mbk represents it as a
//    sequence of 1 step).

#include <concepts>
#include <cmath>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "mbk/core/error.hpp"
#include "mbk/nn/dense.hpp"
#include "mbk/nn/gru.hpp"
#include "mbk/nn/lstm.hpp"
#include "mbk/nn/recurrent_workspace.hpp"
#include "mbk/nn/sequence_batch.hpp"

namespace mbk::nn {

template <std::floating_point T>
using layer = std::variant<dense<T>, lstm<T>, gru<T>>;

/// "dense", "lstm" or "gru".
template <std::floating_point T>
[[nodiscard]] std::string_view layer_kind(const layer<T>& l) noexcept {
  constexpr std::string_view kinds[] = {"dense", "lstm", "gru"};
  return kinds[l.index()];
}

/// Scratch buffers of sequential::predict (two ping-pong activations and the recurrent
/// workspace). Reusing one across calls of the same or smaller size allocates nothing.
template <std::floating_point T>
struct sequential_workspace {
  sequence_batch<T> ping, pong;
  recurrent_workspace<T> recurrent;
};

template <std::floating_point T>
class sequential {
 public:
  using scalar_type = T;

  /// Throws mbk::invalid_argument naming the layer (index, kind, name) and the mismatch.
  sequential(index_t input_size, std::vector<layer<T>> layers) : input_size_(input_size), layers_(std::move(layers)) {
    MBK_EXPECTS(input_size_ >= 1, "input_size", input_size_, "expected >= 1");
    MBK_EXPECTS(!layers_.empty(), "layers", "none", "expected at least one layer");
    index_t width = input_size_;
    bool has_time_axis = true;
    for (std::size_t i = 0; i < layers_.size(); ++i) {
      const std::string where = describe(i);
      std::visit(
          [&](const auto& l) {
            try {
              l.validate();
            } catch (const invalid_argument& e) {
              throw invalid_argument(where + ": " + e.what());
            }
            if (l.input_size() != width)
              throw_invalid_argument(where + " input size", l.input_size(),
                                     "expected " + std::to_string(width) + ", the output size of " +
                                         (i == 0 ? std::string("the model input") : describe(i - 1)));
            if (needs_time_axis(l) && !has_time_axis)
              throw_invalid_argument(where + " input", "the last step only",
                                     "expected a sequence: " + describe(i - 1) +
                                         " has return_sequences = false, which removes the time axis");
            has_time_axis = has_time_axis && keeps_time_axis(l);
            width = l.output_size();
          },
          layers_[i]);
    }
    output_size_ = width;
    returns_sequences_ = has_time_axis;
  }

  [[nodiscard]] index_t input_size() const noexcept { return input_size_; }
  [[nodiscard]] index_t output_size() const noexcept { return output_size_; }
  /// False when a recurrent layer returns only its last step (the output then has 1 step).
  [[nodiscard]] bool returns_sequences() const noexcept { return returns_sequences_; }
  [[nodiscard]] const std::vector<layer<T>>& layers() const noexcept { return layers_; }

  /// Runs every layer on `in` (batch x steps x input_size, all finite) into `out` (another object;
  /// resized to batch x steps x output_size, or batch x 1 x output_size without returned sequences).
  /// Throws mbk::invalid_argument for a wrong feature count or a non-finite input value (an LSTM
  /// would carry a NaN into every later step: missing data must be handled before).
  void predict(const sequence_batch<T>& in, sequence_batch<T>& out, sequential_workspace<T>& ws) const {
    MBK_EXPECTS(in.features() == input_size_, "input features", in.features(),
                "expected the model's input size " + std::to_string(input_size_));
    MBK_EXPECTS(&in != &out, "out", "the input batch", "expected a different object than the input");
    check_finite(in);
    const sequence_batch<T>* src = &in;
    for (std::size_t i = 0; i < layers_.size(); ++i) {
      sequence_batch<T>& dst = i + 1 == layers_.size() ? out : (i % 2 == 0 ? ws.ping : ws.pong);
      std::visit(
          [&](const auto& l) {
            if constexpr (std::is_same_v<std::decay_t<decltype(l)>, dense<T>>)
              l.forward(*src, dst);
            else
              l.forward(*src, dst, ws.recurrent);
          },
          layers_[i]);
      src = &dst;
    }
  }

  /// predict() with a fresh workspace and output.
  [[nodiscard]] sequence_batch<T> predict(const sequence_batch<T>& in) const {
    sequential_workspace<T> ws;
    sequence_batch<T> out;
    predict(in, out, ws);
    return out;
  }

  /// The same model with weights converted to U (e.g. a float model for speed).
  template <std::floating_point U>
  [[nodiscard]] sequential<U> cast() const {
    std::vector<layer<U>> converted;
    converted.reserve(layers_.size());
    for (const auto& l : layers_)
      std::visit([&](const auto& x) { converted.emplace_back(x.template cast<U>()); }, l);
    return sequential<U>(input_size_, std::move(converted));
  }

 private:
  template <class L>
  static bool needs_time_axis(const L& l) {
    if constexpr (std::is_same_v<L, dense<T>>)
      return l.time_distributed;
    else
      return true;
  }
  template <class L>
  static bool keeps_time_axis(const L& l) {
    if constexpr (std::is_same_v<L, dense<T>>)
      return true;
    else
      return l.return_sequences;
  }
  [[nodiscard]] std::string describe(std::size_t i) const {
    std::string s = "layers[" + std::to_string(i) + "] (";
    s.append(layer_kind<T>(layers_[i]));
    const std::string& name = std::visit([](const auto& l) -> const std::string& { return l.name; }, layers_[i]);
    if (!name.empty()) s.append(" '").append(name).append("'");
    return s + ")";
  }
  static void check_finite(const sequence_batch<T>& in) {
    for (index_t b = 0; b < in.batch(); ++b)
      for (index_t t = 0; t < in.steps(); ++t)
        for (index_t f = 0; f < in.features(); ++f)
          if (!std::isfinite(in(b, t, f)))
            throw_invalid_argument("input(" + std::to_string(b) + ", " + std::to_string(t) + ", " + std::to_string(f) + ")",
                                   in(b, t, f), "expected a finite value (handle missing data before the network)");
  }

  index_t input_size_ = 0, output_size_ = 0;
  bool returns_sequences_ = true;
  std::vector<layer<T>> layers_;
};

}  // namespace mbk::nn
