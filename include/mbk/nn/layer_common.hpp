#pragma once
// What every mbk::nn layer shares: the affine map of all rows at once (one GEMM) and the check of
// a weight's shape against the layer's sizes.

#include <Eigen/Core>
#include <algorithm>
#include <concepts>
#include <string>
#include <string_view>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/nn/sequence_batch.hpp"

namespace mbk::nn {

/// out = x * kernel + bias for every row of x (x: n x in, kernel: in x m, bias: 1 x m, out: n x m).
/// The bias is written first and the product accumulated onto it, so this is one pass of the
/// output plus one GEMM. This is Dense over every step, and the input half of a recurrent layer
/// for every step of every sequence before its time loop starts.
template <std::floating_point T>
void affine_rows(Eigen::Map<const row_matrix<T>> x, const row_matrix<T>& kernel, const row_vector<T>& bias,
                 Eigen::Map<row_matrix<T>> out) {
  out.rowwise() = bias;
  if (x.rows() > 0 && x.cols() > 0) out.noalias() += x * kernel;
}

namespace detail {

/// Copies a layer's output vector (out.features() values) to step t of sequence b of `out`.
template <std::floating_point T>
void store_step(const T* values, sequence_batch<T>& out, index_t b, index_t t) {
  const auto dst = out.step(b, t);
  std::copy(values, values + dst.size(), dst.data());
}

/// Throws mbk::invalid_argument "<layer>.<weight>: shape R x C, expected ER x EC (<why>)".
inline void expect_shape(std::string_view layer, std::string_view weight, index_t rows, index_t cols,
                         index_t expected_rows, index_t expected_cols, std::string_view why) {
  if (rows == expected_rows && cols == expected_cols) return;
  std::string where(layer.empty() ? std::string_view("layer") : layer);
  where.append(".").append(weight);
  std::string shape = std::to_string(rows);
  shape.append(" x ").append(std::to_string(cols));
  std::string expected = "expected ";
  expected.append(std::to_string(expected_rows)).append(" x ").append(std::to_string(expected_cols));
  expected.append(" (").append(why).append(")");
  throw_invalid_argument(where + " shape", shape, expected);
}

}  // namespace detail
}  // namespace mbk::nn
