#pragma once
// Time series as mbk's interpolation and filtering kernels see them: a strided view of samples
// (one channel of a frames x channels matrix, a marker coordinate, a plain vector) and the runs of
// present / missing samples in it.

#include <Eigen/Core>
#include <concepts>
#include <span>
#include <type_traits>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/scalar.hpp"

namespace mbk {

/// Writable strided view of a series: binds to a VectorX, a Map, a column of a row-major matrix
/// (inner stride = number of channels), a row of a column-major one.
template <class T>
using series_ref = Eigen::Ref<VecX<T>, 0, Eigen::InnerStride<>>;
/// Read-only strided view of a series.
template <class T>
using const_series_ref = Eigen::Ref<const VecX<T>, 0, Eigen::InnerStride<>>;

/// An Eigen vector expression with direct, writable access (VectorXd, Map, matrix column, ...).
template <class V>
concept WritableSeries =
    std::is_base_of_v<Eigen::DenseBase<std::remove_cvref_t<V>>, std::remove_cvref_t<V>> &&
    (std::remove_cvref_t<V>::ColsAtCompileTime == 1 || std::remove_cvref_t<V>::RowsAtCompileTime == 1) &&
    ((std::remove_cvref_t<V>::Flags & Eigen::LvalueBit) != 0) &&
    (!std::is_const_v<std::remove_reference_t<V>>) && RealScalar<typename std::remove_cvref_t<V>::Scalar>;

/// An Eigen matrix expression (frames x channels) with writable direct access.
template <class M>
concept WritableChannels =
    std::is_base_of_v<Eigen::DenseBase<std::remove_cvref_t<M>>, std::remove_cvref_t<M>> &&
    ((std::remove_cvref_t<M>::Flags & Eigen::LvalueBit) != 0) &&
    (!std::is_const_v<std::remove_reference_t<M>>) && RealScalar<typename std::remove_cvref_t<M>::Scalar>;

/// Half-open range [begin, end) of sample indices.
struct sample_run {
  index_t begin = 0;
  index_t end = 0;
  [[nodiscard]] index_t size() const noexcept { return end - begin; }
  friend bool operator==(const sample_run&, const sample_run&) = default;
};

/// Maximal runs of consecutive indices i in [0, n) with pred(i) true, in order, into `runs`
/// (cleared first; its capacity is reused).
template <class Pred>
void runs_where(index_t n, Pred&& pred, std::vector<sample_run>& runs) {
  runs.clear();
  index_t i = 0;
  while (i < n) {
    while (i < n && !pred(i)) ++i;
    if (i == n) break;
    const index_t begin = i;
    while (i < n && pred(i)) ++i;
    runs.push_back({begin, i});
  }
}

/// Maximal runs of consecutive indices i in [0, n) with pred(i) true, in order.
template <class Pred>
[[nodiscard]] std::vector<sample_run> runs_where(index_t n, Pred&& pred) {
  std::vector<sample_run> runs;
  runs_where(n, pred, runs);
  return runs;
}

/// Whether sample x counts as present: finite, and non-zero when zeros are declared missing
/// (Pose2Sim writes 0 for a missing coordinate).
template <RealScalar T>
[[nodiscard]] constexpr bool is_present_sample(T x, bool zeros_missing) noexcept {
  return is_present(x) && !(zeros_missing && x == T(0));
}

/// Rows of q (frames x channels, t their times) with a non-finite value, filled by linear
/// interpolation between the nearest complete rows, held constant beyond the first and last;
/// returns how many rows were filled (none when no row is complete).
template <class M>
index_t fill_incomplete_rows_linearly(std::span<const double> t, M& q) {
  std::vector<index_t> complete;
  for (index_t r = 0; r < q.rows(); ++r)
    if (q.row(r).allFinite()) complete.push_back(r);
  if (complete.empty()) return 0;
  index_t filled = 0;
  std::size_t k = 0;
  for (index_t r = 0; r < q.rows(); ++r) {
    while (k + 1 < complete.size() && complete[k + 1] <= r) ++k;
    if (complete[k] == r) continue;
    ++filled;
    const index_t a = complete[k], b = k + 1 < complete.size() ? complete[k + 1] : complete[k];
    if (r < a || a == b) {
      q.row(r) = q.row(r < a ? a : b);
      continue;
    }
    const double w = (t[static_cast<std::size_t>(r)] - t[static_cast<std::size_t>(a)]) /
                     (t[static_cast<std::size_t>(b)] - t[static_cast<std::size_t>(a)]);
    q.row(r) = (1 - w) * q.row(a) + w * q.row(b);
  }
  return filled;
}

}  // namespace mbk
