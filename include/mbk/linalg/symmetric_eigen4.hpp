#pragma once
// Eigen-decomposition of a symmetric 4x4 matrix by the cyclic Jacobi method.
//
// Each step annihilates one off-diagonal pair (p, q) with a plane rotation J: M <- J^T M J,
// V <- V J, using the stable formulas of Golub & Van Loan, Matrix Computations (4th ed.),
// Algorithm 8.5.1 (sym.schur2):
//   tau = (m_qq - m_pp) / (2 m_pq),  t = sign(tau) / (|tau| + sqrt(1 + tau^2)),
//   c = 1 / sqrt(1 + t^2),  s = t c,  m_pp -= t m_pq,  m_qq += t m_pq.
// Sweeps visit the six pairs row by row. A pair is skipped when it is already negligible in the
// *relative* sense of Demmel & Veselic ("Jacobi's method is more accurate than QR", SIAM J.
// Matrix Anal. Appl. 13, 1992):  |m_pq| <= eps sqrt(|m_pp|) sqrt(|m_qq|).  With that criterion
// the method computes the eigenvalues of a positive definite M to high relative accuracy (the
// error depends on the conditioning of D^-1 M D^-1, D = diag(sqrt(m_ii)), not of M), which is
// what the smallest eigenpair of a Gram matrix A^T A needs. Convergence is quadratic: 3 to 5
// sweeps at double precision for the DLT's Gram matrices.

#include <Eigen/Core>
#include <cmath>
#include <limits>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/scalar.hpp"

namespace mbk::linalg {

template <class T>
struct symmetric_eigen4_result {
  Vec4<T> eigenvalues;   ///< unsorted: eigenvalues[i] belongs to eigenvectors.col(i)
  Mat4<T> eigenvectors;  ///< orthonormal columns
  int sweeps = 0;        ///< sweeps performed (the last one found nothing to rotate)
  bool converged = false;
};

/// Eigenvalues and eigenvectors of the symmetric matrix M (only its upper triangle is read).
/// A non-finite M gives NaN eigenvalues and vectors and converged == false (no exception).
template <RealScalar T>
[[nodiscard]] symmetric_eigen4_result<T> symmetric_eigen4(const Mat4<T>& M, int max_sweeps = 16) {
  using std::abs;
  using std::sqrt;
  constexpr T eps = std::numeric_limits<T>::epsilon();
  // Full symmetric working copy; rotations update both triangles so every read is direct.
  T a[4][4];
  for (int i = 0; i < 4; ++i)
    for (int j = i; j < 4; ++j) a[i][j] = a[j][i] = M(i, j);
  T v[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};

  symmetric_eigen4_result<T> out;
  for (int i = 0; i < 4; ++i)
    for (int j = i; j < 4; ++j)
      if (!std::isfinite(a[i][j])) {
        out.eigenvalues.setConstant(std::numeric_limits<T>::quiet_NaN());
        out.eigenvectors.setConstant(std::numeric_limits<T>::quiet_NaN());
        return out;
      }
  for (int sweep = 1; sweep <= max_sweeps; ++sweep) {
    out.sweeps = sweep;
    bool rotated = false;
    for (int p = 0; p < 3; ++p) {
      for (int q = p + 1; q < 4; ++q) {
        const T apq = a[p][q];
        if (!(abs(apq) > eps * sqrt(abs(a[p][p])) * sqrt(abs(a[q][q])))) continue;
        rotated = true;
        const T tau = (a[q][q] - a[p][p]) / (T(2) * apq);
        // For huge |tau|, 1 + tau^2 overflows; t -> 1 / (2 tau) there.
        const T t = abs(tau) > T(1) / eps ? T(1) / (T(2) * tau)
                                           : (tau >= T(0) ? T(1) : T(-1)) / (abs(tau) + sqrt(T(1) + tau * tau));
        const T c = T(1) / sqrt(T(1) + t * t);
        const T s = t * c;
        a[p][p] -= t * apq;
        a[q][q] += t * apq;
        a[p][q] = a[q][p] = T(0);
        for (int k = 0; k < 4; ++k) {
          if (k != p && k != q) {
            const T akp = a[k][p], akq = a[k][q];
            a[k][p] = a[p][k] = c * akp - s * akq;
            a[k][q] = a[q][k] = s * akp + c * akq;
          }
          const T vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
    }
    if (!rotated) {
      out.converged = true;
      break;
    }
  }
  for (int i = 0; i < 4; ++i) {
    out.eigenvalues[i] = a[i][i];
    for (int k = 0; k < 4; ++k) out.eigenvectors(k, i) = v[k][i];
  }
  return out;
}

}  // namespace mbk::linalg
