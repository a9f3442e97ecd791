#pragma once
// ndarray<T>: a small n-dimensional array (shape + contiguous row-major data), the container that
// NumPy files (.npy / .npz, read by mbk::io) are loaded into. It owns its data and views it as
// Eigen maps without copying, so that kernels (LSTM weights, body-model blend shapes) use plain
// Eigen. any_ndarray holds an ndarray of whichever element type a file declared.
//
// Class invariant: data().size() == product of shape() (1 for rank 0), every extent >= 0.
//
// Storage is a std::vector whose allocator default-initialises instead of value-initialising, so
// ndarray<T>::uninitialized(shape) costs no zero-fill: a reader that overwrites every element
// (io::read_npy reads the file straight into the array) saves a full pass over the memory, which
// for a 15 MB array is more than the read itself (docs/performance.md, NPY).

#include <Eigen/Core>
#include <concepts>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"

namespace mbk {

/// Element types an ndarray may hold (the NumPy dtypes mbk reads and writes).
enum class element_type : unsigned char { float32, float64, int32, int64 };

/// The C++ types matching element_type.
template <class T>
concept ndarray_element =
    std::same_as<T, float> || std::same_as<T, double> || std::same_as<T, std::int32_t> || std::same_as<T, std::int64_t>;

template <ndarray_element T>
[[nodiscard]] constexpr element_type element_type_of() noexcept {
  if constexpr (std::same_as<T, float>) return element_type::float32;
  else if constexpr (std::same_as<T, double>) return element_type::float64;
  else if constexpr (std::same_as<T, std::int32_t>) return element_type::int32;
  else return element_type::int64;
}

/// "float32", "float64", "int32", "int64" (NumPy's names).
[[nodiscard]] constexpr std::string_view to_string(element_type t) noexcept {
  switch (t) {
    case element_type::float32: return "float32";
    case element_type::float64: return "float64";
    case element_type::int32: return "int32";
    case element_type::int64: return "int64";
  }
  return "?";
}

/// Size in bytes of one element.
[[nodiscard]] constexpr std::size_t size_of(element_type t) noexcept {
  return (t == element_type::float32 || t == element_type::int32) ? 4 : 8;
}

/// Number of elements of a shape; nullopt-like -1 when an extent is negative or the product
/// overflows index_t (callers turn that into their own error).
[[nodiscard]] inline index_t shape_product(std::span<const index_t> shape) noexcept {
  index_t n = 1;
  for (index_t d : shape) {
    if (d < 0) return -1;
    if (d != 0 && n > std::numeric_limits<index_t>::max() / d) return -1;
    n *= d;
  }
  return n;
}

namespace detail {
/// std::allocator, except that a value-initialising construct (vector::resize(n)) leaves
/// trivial elements uninitialised; every other construct is std::allocator's.
template <class T>
struct default_init_allocator : std::allocator<T> {
  using std::allocator<T>::allocator;
  template <class U>
  struct rebind {
    using other = default_init_allocator<U>;
  };
  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};
}  // namespace detail

template <ndarray_element T>
class ndarray {
 public:
  using value_type = T;
  using shape_type = std::vector<index_t>;
  using matrix_map = Eigen::Map<MatXRowMajor<T>>;
  using const_matrix_map = Eigen::Map<const MatXRowMajor<T>>;
  using vector_map = Eigen::Map<VecX<T>>;
  using const_vector_map = Eigen::Map<const VecX<T>>;

  /// An empty rank-1 array (shape {0}).
  ndarray() : shape_{0} {}

  /// Array of the given shape filled with `fill`.
  explicit ndarray(shape_type shape, T fill = T{}) : shape_(std::move(shape)) {
    data_.assign(static_cast<std::size_t>(checked_size(shape_)), fill);
  }

  /// Array of the given shape holding a copy of `data` (row-major); data.size() must match the
  /// shape.
  ndarray(shape_type shape, std::span<const T> data) : shape_(std::move(shape)) {
    const index_t n = checked_size(shape_);
    MBK_EXPECTS(static_cast<index_t>(data.size()) == n, "data.size()", data.size(),
                "expected the product of the shape (" + std::to_string(n) + ")");
    data_.assign(data.begin(), data.end());
  }
  ndarray(shape_type shape, const std::vector<T>& data) : ndarray(std::move(shape), std::span<const T>(data)) {}

  /// Array of the given shape whose elements are left uninitialised, for a caller that writes
  /// every one of them before reading any (no zero-fill pass).
  [[nodiscard]] static ndarray uninitialized(shape_type shape) {
    ndarray a;
    a.shape_ = std::move(shape);
    a.data_.resize(static_cast<std::size_t>(checked_size(a.shape_)));
    return a;
  }

  /// Copy of an Eigen matrix as a rank-2 array (rows, cols) in row-major order.
  template <class Derived>
  [[nodiscard]] static ndarray from_matrix(const Eigen::MatrixBase<Derived>& m) {
    ndarray a(shape_type{m.rows(), m.cols()});
    a.matrix() = m.template cast<T>();
    return a;
  }

  [[nodiscard]] static constexpr element_type type() noexcept { return element_type_of<T>(); }
  [[nodiscard]] index_t rank() const noexcept { return static_cast<index_t>(shape_.size()); }
  [[nodiscard]] const shape_type& shape() const noexcept { return shape_; }
  /// Extent of axis `axis` (0-based).
  [[nodiscard]] index_t extent(index_t axis) const {
    MBK_EXPECTS(axis >= 0 && axis < rank(), "axis", axis, "expected 0 <= axis < rank " + std::to_string(rank()));
    return shape_[static_cast<std::size_t>(axis)];
  }
  [[nodiscard]] index_t size() const noexcept { return static_cast<index_t>(data_.size()); }

  [[nodiscard]] std::span<T> data() noexcept { return data_; }
  [[nodiscard]] std::span<const T> data() const noexcept { return data_; }

  /// Element at a full multi-index (one index per axis), bounds-checked.
  [[nodiscard]] T& operator()(std::initializer_list<index_t> idx) { return data_[flat_index(idx)]; }
  [[nodiscard]] const T& operator()(std::initializer_list<index_t> idx) const { return data_[flat_index(idx)]; }

  /// The array as a matrix: rank 2 as (rows, cols), rank 1 as a column (n, 1), rank 0 as (1, 1).
  /// Higher ranks need reshaped(), which states the intended grouping of axes.
  [[nodiscard]] matrix_map matrix() {
    const auto [r, c] = matrix_shape();
    return matrix_map(data_.data(), r, c);
  }
  [[nodiscard]] const_matrix_map matrix() const {
    const auto [r, c] = matrix_shape();
    return const_matrix_map(data_.data(), r, c);
  }
  /// The data as a rows x cols row-major matrix; rows * cols must equal size().
  [[nodiscard]] matrix_map reshaped(index_t rows, index_t cols) {
    check_reshape(rows, cols);
    return matrix_map(data_.data(), rows, cols);
  }
  [[nodiscard]] const_matrix_map reshaped(index_t rows, index_t cols) const {
    check_reshape(rows, cols);
    return const_matrix_map(data_.data(), rows, cols);
  }
  /// All elements in row-major order as a column vector.
  [[nodiscard]] vector_map vector() { return vector_map(data_.data(), size()); }
  [[nodiscard]] const_vector_map vector() const { return const_vector_map(data_.data(), size()); }

  /// Element-wise converting copy (static_cast): float32 -> float64 and int32 -> float64 are
  /// exact; int64 -> float64 rounds above 2^53, narrowing conversions round or truncate.
  template <ndarray_element U>
  [[nodiscard]] ndarray<U> cast() const {
    ndarray<U> out = ndarray<U>::uninitialized(shape_);
    const std::span<U> dst = out.data();
    for (std::size_t i = 0; i < data_.size(); ++i) dst[i] = static_cast<U>(data_[i]);
    return out;
  }

  friend bool operator==(const ndarray&, const ndarray&) = default;

 private:
  static index_t checked_size(const shape_type& shape) {
    const index_t n = shape_product(shape);
    if (n < 0) throw invalid_argument("ndarray shape: expected non-negative extents whose product fits index_t");
    return n;
  }
  std::size_t flat_index(std::initializer_list<index_t> idx) const {
    MBK_EXPECTS(static_cast<index_t>(idx.size()) == rank(), "number of indices", idx.size(),
                "expected one index per axis (rank " + std::to_string(rank()) + ")");
    index_t flat = 0;
    std::size_t axis = 0;
    for (index_t i : idx) {
      MBK_EXPECTS(i >= 0 && i < shape_[axis], "index", i,
                  "expected 0 <= index < " + std::to_string(shape_[axis]) + " on axis " + std::to_string(axis));
      flat = flat * shape_[axis] + i;
      ++axis;
    }
    return static_cast<std::size_t>(flat);
  }
  std::pair<index_t, index_t> matrix_shape() const {
    if (rank() == 0) return {1, 1};
    if (rank() == 1) return {shape_[0], 1};
    MBK_EXPECTS(rank() == 2, "rank", rank(), "matrix() needs rank <= 2; use reshaped(rows, cols)");
    return {shape_[0], shape_[1]};
  }
  void check_reshape(index_t rows, index_t cols) const {
    MBK_EXPECTS(rows >= 0 && cols >= 0 && rows * cols == size(), "rows x cols",
                std::to_string(rows) + " x " + std::to_string(cols),
                "expected a shape with " + std::to_string(size()) + " elements");
  }

  shape_type shape_;
  std::vector<T, detail::default_init_allocator<T>> data_;
};

/// An ndarray of any supported element type, as read from a file whose dtype is only known at
/// run time. get<T>() returns the array when T is its element type; cast<T>() converts.
class any_ndarray {
 public:
  using variant_type = std::variant<ndarray<float>, ndarray<double>, ndarray<std::int32_t>, ndarray<std::int64_t>>;

  any_ndarray() = default;
  template <ndarray_element T>
  any_ndarray(ndarray<T> a) : v_(std::move(a)) {}  // NOLINT(google-explicit-constructor): a value wrapper

  [[nodiscard]] element_type type() const noexcept {
    return std::visit([](const auto& a) { return a.type(); }, v_);
  }
  [[nodiscard]] const std::vector<index_t>& shape() const noexcept {
    return std::visit([](const auto& a) -> const std::vector<index_t>& { return a.shape(); }, v_);
  }
  [[nodiscard]] index_t rank() const noexcept { return static_cast<index_t>(shape().size()); }
  [[nodiscard]] index_t size() const noexcept {
    return std::visit([](const auto& a) { return a.size(); }, v_);
  }

  template <ndarray_element T>
  [[nodiscard]] bool holds() const noexcept {
    return std::holds_alternative<ndarray<T>>(v_);
  }
  /// The array itself; throws mbk::invalid_argument naming both types when T is not its type.
  template <ndarray_element T>
  [[nodiscard]] const ndarray<T>& get() const {
    check_type<T>();
    return std::get<ndarray<T>>(v_);
  }
  template <ndarray_element T>
  [[nodiscard]] ndarray<T>& get() {
    check_type<T>();
    return std::get<ndarray<T>>(v_);
  }
  /// Converting copy to element type T (see ndarray::cast for which conversions are exact).
  template <ndarray_element T>
  [[nodiscard]] ndarray<T> cast() const {
    return std::visit([](const auto& a) { return a.template cast<T>(); }, v_);
  }

  template <class F>
  decltype(auto) visit(F&& f) const {
    return std::visit(std::forward<F>(f), v_);
  }
  template <class F>
  decltype(auto) visit(F&& f) {
    return std::visit(std::forward<F>(f), v_);
  }

  friend bool operator==(const any_ndarray&, const any_ndarray&) = default;

 private:
  template <ndarray_element T>
  void check_type() const {
    if (!holds<T>())
      throw_invalid_argument("ndarray element type", to_string(type()),
                             std::string("expected ") + std::string(to_string(element_type_of<T>())));
  }

  variant_type v_;
};

}  // namespace mbk
