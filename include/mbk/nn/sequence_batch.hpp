#pragma once
// sequence_batch: what mbk::nn layers read and write, a batch of equally long sequences of
// feature vectors, i.e. Keras's (batch, time, features) tensor.
//
// Layout: contiguous, row-major, batch-major: element (b, t, f) is at (b * steps + t) * features
// + f. Viewed as a (batch * steps) x features matrix, one row per (sequence, step), a layer that
// acts on every step independently (Dense, the input projection of an LSTM) is one GEMM over all
// rows. resize() keeps the storage when it is large enough, so a buffer reused across calls stops
// allocating once it has reached its largest size.

#include <Eigen/Core>
#include <algorithm>
#include <concepts>
#include <cstddef>
#include <span>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"

namespace mbk::nn {

/// Row-major dynamic matrix, the layout of Keras weight matrices (inputs x outputs).
template <std::floating_point T>
using row_matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
/// Dynamic row vector (biases, one step's features).
template <std::floating_point T>
using row_vector = Eigen::Matrix<T, 1, Eigen::Dynamic>;

template <std::floating_point T>
class sequence_batch {
 public:
  using scalar_type = T;
  using rows_map = Eigen::Map<row_matrix<T>>;
  using const_rows_map = Eigen::Map<const row_matrix<T>>;

  sequence_batch() = default;
  /// batch x steps x features elements, all equal to `fill`.
  sequence_batch(index_t batch, index_t steps, index_t features, T fill = T(0)) {
    resize(batch, steps, features);
    std::fill(data_.begin(), data_.end(), fill);
  }

  [[nodiscard]] index_t batch() const noexcept { return batch_; }
  [[nodiscard]] index_t steps() const noexcept { return steps_; }
  [[nodiscard]] index_t features() const noexcept { return features_; }
  [[nodiscard]] index_t size() const noexcept { return batch_ * steps_ * features_; }

  /// New shape; the contents are unspecified afterwards. Allocates only when the new size exceeds
  /// every size this buffer has had.
  void resize(index_t batch, index_t steps, index_t features) {
    MBK_EXPECTS(batch >= 0, "batch", batch, "expected >= 0");
    MBK_EXPECTS(steps >= 0, "steps", steps, "expected >= 0");
    MBK_EXPECTS(features >= 0, "features", features, "expected >= 0");
    batch_ = batch;
    steps_ = steps;
    features_ = features;
    data_.resize(static_cast<std::size_t>(batch * steps * features));
  }

  /// (batch * steps) x features view: row b * steps + t is step t of sequence b.
  [[nodiscard]] rows_map rows() { return rows_map(data_.data(), batch_ * steps_, features_); }
  [[nodiscard]] const_rows_map rows() const { return const_rows_map(data_.data(), batch_ * steps_, features_); }
  /// steps x features view of sequence b.
  [[nodiscard]] rows_map sequence(index_t b) { return rows_map(row_pointer(b, 0), steps_, features_); }
  [[nodiscard]] const_rows_map sequence(index_t b) const {
    return const_rows_map(row_pointer(b, 0), steps_, features_);
  }
  /// The features of step t of sequence b.
  [[nodiscard]] std::span<T> step(index_t b, index_t t) {
    return {row_pointer(b, t), static_cast<std::size_t>(features_)};
  }
  [[nodiscard]] std::span<const T> step(index_t b, index_t t) const {
    return {row_pointer(b, t), static_cast<std::size_t>(features_)};
  }

  [[nodiscard]] T& operator()(index_t b, index_t t, index_t f) { return row_pointer(b, t)[f]; }
  [[nodiscard]] const T& operator()(index_t b, index_t t, index_t f) const { return row_pointer(b, t)[f]; }

  [[nodiscard]] std::span<T> data() noexcept { return {data_.data(), static_cast<std::size_t>(size())}; }
  [[nodiscard]] std::span<const T> data() const noexcept { return {data_.data(), static_cast<std::size_t>(size())}; }

 private:
  [[nodiscard]] T* row_pointer(index_t b, index_t t) {
    return data_.data() + static_cast<std::size_t>((b * steps_ + t) * features_);
  }
  [[nodiscard]] const T* row_pointer(index_t b, index_t t) const {
    return data_.data() + static_cast<std::size_t>((b * steps_ + t) * features_);
  }

  index_t batch_ = 0, steps_ = 0, features_ = 0;
  std::vector<T> data_;
};

}  // namespace mbk::nn
