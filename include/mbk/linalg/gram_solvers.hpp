#pragma once
// The fast null-vector solvers: the eigenvector of the smallest eigenvalue of the 4x4 Gram
// matrix M = A^T A, found by inverse iteration (gram_inverse_solver, the default) or by cyclic
// Jacobi (gram_jacobi_solver, symmetric_eigen4.hpp), then *certified*; a problem that cannot be
// certified goes to Eigen's JacobiSVD on A.
//
// Why they are fast: M takes 10 multiply-adds per row of A and the eigen-problem is 4x4 whatever
// the number of views. Inverse iteration x <- M^-1 x / |M^-1 x| (one LDL^T of M, then two
// triangular solves per step) converges by the factor lambda_1 / lambda_2 per step (eigenvalues
// in increasing order): 2 steps for exact data, 4 to 8 with pixel noise. Jacobi needs 5 sweeps
// of 6 rotations. No allocation, no QR.
//
// Where the Gram route loses digits: forming M squares the conditioning. A rounding error of size
// eps |A|^2 in M moves the smallest eigenvector by about eps * trace(M) / (lambda_2 - lambda_1)
// (Davis-Kahan), whereas an SVD of A moves it by about eps * sigma_1 / (sigma_3 - sigma_4), the
// square root of that factor. So the route is as good as the SVD while the relative gap
// g = (lambda_2 - lambda_1) / trace(M) is not small, and loses digits as g shrinks: nearly
// collinear rays, weights spread over many orders of magnitude (light rows vanish below the
// rounding of M), exact rank deficiency.
//
// The guard is an a-posteriori certificate, checked on every answer whatever produced it. With
// rho = v^T M v, r = M v - rho v, and Q an orthonormal basis of v's complement:
//   (1) |r| <= 16 eps trace(M), and
//   (2) Q^T M Q - (rho + tau trace(M)) I is positive definite (an LDL^T with positive pivots),
// every unit vector u orthogonal to v has u^T M u >= rho + tau trace(M), and then the angle
// between v and the true smallest eigenvector of M satisfies  sin(theta) <= 2 |r| / (tau trace M)
// (expand the eigenvector as cos(theta) v + sin(theta) u in its Rayleigh quotient). With
// tau = 1e-4 (default min_relative_gap) that is <= 32 eps / tau ~ 7e-11, plus the formation error
// of M, <= m eps / tau; in practice the answers agree with JacobiSVD to 1e-15. A failed
// certificate, an M that overflowed or underflowed, or a non-converged iteration hands the
// problem to JacobiSVD. On real DLT problems g is 1e-3 to 0.3 and the fallback is rare (a few
// per mille of random two-view problems, mostly nearly collinear rays).
//
// Why not normalise the rows of A first (a common precision trick): dividing rows by their norms
// changes the weighted least-squares problem itself (it is a re-weighting), so the answer would
// no longer be Pose2Sim's weighted DLT. The certificate keeps the problem and switches method.

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <tuple>
#include <utility>

#include "mbk/linalg/eigen_svd_solvers.hpp"
#include "mbk/linalg/null_vector.hpp"
#include "mbk/linalg/symmetric_eigen4.hpp"

namespace mbk::linalg {

/// M = A^T A (full symmetric 4x4), accumulated one rank-1 update per row.
template <RealScalar T>
[[nodiscard]] Mat4<T> gram_matrix(const rows_x4_cref<T>& A) {
  T m[10] = {};  // upper triangle, row by row
  for (index_t r = 0; r < A.rows(); ++r) {
    const T a0 = A(r, 0), a1 = A(r, 1), a2 = A(r, 2), a3 = A(r, 3);
    m[0] += a0 * a0, m[1] += a0 * a1, m[2] += a0 * a2, m[3] += a0 * a3;
    m[4] += a1 * a1, m[5] += a1 * a2, m[6] += a1 * a3;
    m[7] += a2 * a2, m[8] += a2 * a3;
    m[9] += a3 * a3;
  }
  Mat4<T> M;
  M << m[0], m[1], m[2], m[3],  //
      m[1], m[4], m[5], m[6],   //
      m[2], m[5], m[7], m[8],   //
      m[3], m[6], m[8], m[9];
  return M;
}

/// The certificate above: true when the unit vector v is certified as the smallest eigenvector
/// of the symmetric positive semi-definite M with relative gap >= tau. rho receives v^T M v.
template <RealScalar T>
[[nodiscard]] bool certify_smallest_eigenvector(const Mat4<T>& M, const Vec4<T>& v, T tau, T& rho) {
  using std::abs;
  constexpr T eps = std::numeric_limits<T>::epsilon();
  const T trace = M.trace();
  const Vec4<T> Mv = M * v;
  rho = v.dot(Mv);
  if (!((Mv - rho * v).norm() <= T(16) * eps * trace)) return false;
  // Householder reflector H = I - beta w w^T with H v = -sign(v_k) e_k (k: largest |v_k|), so
  // that the other three columns of H are an orthonormal basis Q of v's complement.
  int k = 0;
  for (int i = 1; i < 4; ++i)
    if (abs(v[i]) > abs(v[k])) k = i;
  Vec4<T> w = v;
  w[k] += v[k] >= T(0) ? T(1) : T(-1);
  const T beta = T(2) / w.squaredNorm();
  // H M H = M - w q^T - q w^T with p = beta M w, q = p - (beta/2)(w^T p) w (Golub & Van Loan 8.3.1).
  const Vec4<T> p = beta * (M * w);
  const Vec4<T> q = p - (T(0.5) * beta * w.dot(p)) * w;
  const Mat4<T> HMH = M - w * q.transpose() - q * w.transpose();
  // C = Q^T M Q - (rho + tau trace) I: rows/columns of HMH other than k; positive definite iff
  // its LDL^T pivots are all positive.
  T C[3][3];
  for (int i = 0, ii = 0; i < 4; ++i) {
    if (i == k) continue;
    for (int j = 0, jj = 0; j < 4; ++j) {
      if (j == k) continue;
      C[ii][jj++] = HMH(i, j);
    }
    C[ii][ii] -= rho + tau * trace;
    ++ii;
  }
  T L[3][3] = {}, d[3];
  for (int j = 0; j < 3; ++j) {
    d[j] = C[j][j];
    for (int kk = 0; kk < j; ++kk) d[j] -= L[j][kk] * L[j][kk] * d[kk];
    if (!(d[j] > T(0))) return false;
    for (int i = j + 1; i < 3; ++i) {
      T t = C[i][j];
      for (int kk = 0; kk < j; ++kk) t -= L[i][kk] * L[j][kk] * d[kk];
      L[i][j] = t / d[j];
    }
  }
  return true;
}

/// Inverse iteration for the eigenvector of the smallest eigenvalue of a symmetric positive
/// semi-definite 4x4 M: one LDL^T (no pivoting; pivots are floored at eps trace(M), which keeps
/// an exactly singular M usable - the solve then amplifies its null direction, which is the
/// point), then x <- M^-1 x / |M^-1 x| from the unit vector of the smallest pivot, until the
/// residual |M x - (x^T M x) x| is at rounding level (16 eps trace) or max_iterations.
template <RealScalar T>
[[nodiscard]] std::pair<Vec4<T>, bool> smallest_eigenvector_by_inverse_iteration(const Mat4<T>& M,
                                                                                  int max_iterations = 32) {
  constexpr T eps = std::numeric_limits<T>::epsilon();
  const T trace = M.trace();
  const T floor = eps * trace;
  T L[4][4] = {}, d[4];
  int smallest = 0;
  for (int j = 0; j < 4; ++j) {
    T s = M(j, j);
    for (int k = 0; k < j; ++k) s -= L[j][k] * L[j][k] * d[k];
    d[j] = s > floor ? s : floor;
    if (d[j] < d[smallest]) smallest = j;
    for (int i = j + 1; i < 4; ++i) {
      T t = M(i, j);
      for (int k = 0; k < j; ++k) t -= L[i][k] * L[j][k] * d[k];
      L[i][j] = t / d[j];
    }
  }
  Vec4<T> x = Vec4<T>::Unit(smallest);
  for (int it = 0; it < max_iterations; ++it) {
    T y[4];
    for (int i = 0; i < 4; ++i) {  // L z = x
      T s = x[i];
      for (int k = 0; k < i; ++k) s -= L[i][k] * y[k];
      y[i] = s;
    }
    for (int i = 0; i < 4; ++i) y[i] /= d[i];  // D w = z
    for (int i = 3; i >= 0; --i) {             // L^T y = w
      T s = y[i];
      for (int k = i + 1; k < 4; ++k) s -= L[k][i] * y[k];
      y[i] = s;
    }
    x = Vec4<T>(y[0], y[1], y[2], y[3]).normalized();
    const Vec4<T> Mx = M * x;
    if ((Mx - x.dot(Mx) * x).norm() <= T(16) * eps * trace) return {x, true};
  }
  return {x, false};
}

enum class gram_method {
  inverse_iteration,  ///< smallest_eigenvector_by_inverse_iteration
  jacobi,             ///< symmetric_eigen4 (all eigenpairs by cyclic Jacobi)
};

/// A certified Gram-matrix solver (see above); Method chooses how the eigenvector is found.
template <RealScalar T, gram_method Method>
class gram_solver {
 public:
  /// min_relative_gap (tau above): the smallest (lambda_2 - lambda_1) / trace(A^T A) for which
  /// the Gram route is trusted.
  explicit gram_solver(T min_relative_gap = T(1e-4)) : min_relative_gap_(min_relative_gap) {}

  [[nodiscard]] T min_relative_gap() const noexcept { return min_relative_gap_; }

  [[nodiscard]] null_vector_result<T> solve(const rows_x4_cref<T>& A) {
    using std::sqrt;
    const Mat4<T> M = gram_matrix<T>(A);
    if (!M.allFinite()) {
      if (!A.allFinite()) return not_finite_result<T>();
      return fallback(A);  // finite A whose Gram matrix overflowed
    }
    // Below sqrt(min normal), products of entries may have underflowed into denormals or zero.
    if (!(M.trace() >= sqrt(std::numeric_limits<T>::min()))) return fallback(A);

    Vec4<T> v;
    if constexpr (Method == gram_method::inverse_iteration) {
      bool converged = false;
      std::tie(v, converged) = smallest_eigenvector_by_inverse_iteration<T>(M);
      if (!converged) return fallback(A);
    } else {
      const symmetric_eigen4_result<T> eig = symmetric_eigen4<T>(M);
      if (!eig.converged) return fallback(A);
      int smallest = 0;
      for (int i = 1; i < 4; ++i)
        if (eig.eigenvalues[i] < eig.eigenvalues[smallest]) smallest = i;
      v = eig.eigenvectors.col(smallest).normalized();
    }
    T rho = T(0);
    if (!certify_smallest_eigenvector<T>(M, v, min_relative_gap_, rho)) return fallback(A);

    null_vector<T> out;
    out.vector = v;
    normalise_sign(out.vector);
    out.sigma_min = rho > T(0) ? sqrt(rho) : T(0);
    out.rank_deficient = false;  // certified: lambda_2 - lambda_1 >= tau trace > 0
    return {out, null_vector_status::ok};
  }

 private:
  [[nodiscard]] null_vector_result<T> fallback(const rows_x4_cref<T>& A) {
    null_vector_result<T> r = reference_.solve(A);
    r.value.used_fallback = true;
    return r;
  }

  T min_relative_gap_;
  jacobi_svd_solver<T> reference_;
};

template <RealScalar T = double>
using gram_inverse_solver = gram_solver<T, gram_method::inverse_iteration>;
template <RealScalar T = double>
using gram_jacobi_solver = gram_solver<T, gram_method::jacobi>;

}  // namespace mbk::linalg
