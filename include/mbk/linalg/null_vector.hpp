#pragma once
// The "null vector" problem of linear triangulation: for an m x 4 matrix A (m >= 4 for a unique
// answer), the unit 4-vector v minimising |A v|, i.e. the right singular vector of A for its
// smallest singular value (Hartley & Zisserman, Multiple View Geometry, 2nd ed., Sec. A5.3).
//
// Every solver of this problem models NullVectorSolver, so the DLT and the robust layer are
// written once and the solver is a template parameter:
//   linalg::jacobi_svd_solver<T>     Eigen's JacobiSVD: the reference (eigen_svd_solvers.hpp)
//   linalg::bdc_svd_solver<T>        Eigen's BDCSVD (eigen_svd_solvers.hpp)
//   linalg::gram_inverse_solver<T>   inverse iteration on A^T A, certified, with JacobiSVD as
//                                    fallback: the fastest, mbk's default (gram_solvers.hpp)
//   linalg::gram_jacobi_solver<T>    cyclic Jacobi on A^T A, same certificate and fallback
//
// Conventions shared by all solvers: v has unit norm and its sign is fixed (v[3] >= 0; when
// v[3] == 0 the entry of largest magnitude is positive), so solvers agree exactly up to rounding.
// rank_deficient reports a numerically two-dimensional (or larger) minimising subspace
// (sigma_3 <= 8 sqrt(m) eps sigma_1): then v is one arbitrary member of it. A non-finite A gives
// status not_finite and a NaN value.

#include <Eigen/Core>
#include <concepts>
#include <limits>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/result.hpp"
#include "mbk/core/scalar.hpp"

namespace mbk::linalg {

/// m x 4 row-major matrix: the layout the DLT builds (two rows per view).
template <class T>
using rows_x4 = Eigen::Matrix<T, Eigen::Dynamic, 4, Eigen::RowMajor>;

/// What a solver is given: any contiguous block of rows of such a matrix, without copy.
template <class T>
using rows_x4_cref = Eigen::Ref<const rows_x4<T>>;

enum class null_vector_status {
  ok,
  not_finite,  ///< A has a NaN or infinite entry
};

template <class T>
struct null_vector {
  Vec4<T> vector = Vec4<T>::Constant(std::numeric_limits<T>::quiet_NaN());  ///< unit norm
  /// min |A v| = sigma_4 (0 when A has fewer than 4 rows). The Gram solvers get it as
  /// sqrt(v^T A^T A v), accurate to about sqrt(eps) sigma_1 in absolute terms.
  T sigma_min = std::numeric_limits<T>::quiet_NaN();
  bool rank_deficient = false;  ///< the minimiser is not unique (see above)
  bool used_fallback = false;   ///< a fast solver handed the problem to its reference path
};

template <class T>
using null_vector_result = result<null_vector<T>, null_vector_status>;

/// A solver of the null-vector problem for scalar type T. solve() may use buffers held by the
/// solver (hence non-const), so one solver object per thread.
template <class S, class T>
concept NullVectorSolver = RealScalar<T> && requires(S& solver, const rows_x4_cref<T>& A) {
  { solver.solve(A) } -> std::same_as<null_vector_result<T>>;
};

/// Applies the sign convention above in place.
template <class T>
void normalise_sign(Vec4<T>& v) {
  if (v[3] < T(0)) {
    v = -v;
  } else if (v[3] == T(0)) {
    index_t i = 0;
    v.cwiseAbs().maxCoeff(&i);
    if (v[i] < T(0)) v = -v;
  }
}

/// The failure value: NaN vector, status not_finite.
template <class T>
[[nodiscard]] null_vector_result<T> not_finite_result() {
  return {null_vector<T>{}, null_vector_status::not_finite};
}

}  // namespace mbk::linalg
