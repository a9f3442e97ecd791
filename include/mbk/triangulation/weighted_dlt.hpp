#pragma once
// Weighted linear triangulation (DLT) of one point from N >= 2 views.
//
// Camera c with projection P_c = K_c [R_c | t_c] (rows P_c^0, P_c^1, P_c^2) sees the point at
// pixel (x_c, y_c) with confidence w_c. Since (x_c, y_c) ~ P_c X for the homogeneous point X,
// each view gives two linear equations, scaled by the confidence as Pose2Sim does
// (common.py, weighted_triangulation; the method's Sec. 3):
//     w_c (P_c^0 - x_c P_c^2) X = 0
//     w_c (P_c^1 - y_c P_c^2) X = 0
// X is the right singular vector of the 2N x 4 matrix A for its smallest singular value (the
// least-squares solution of A X = 0 with |X| = 1, Hartley & Zisserman Sec. 12.2), dehomogenised
// by its 4th component. The weight scales both rows of a view, so a view with confidence 0.9
// pulls 0.81/0.25 times harder than one with 0.5 in the squared algebraic error; multiplying all
// weights by one constant does not change the point.
//
// Statuses: too_few_views (fewer than 2 usable views), not_finite (a non-finite entry reached A),
// degenerate (A has numerical rank < 3, so the point is not unique - e.g. all views from one
// optical centre - or the solution is at infinity, |X_4| <= 8 eps). The DLT has no notion of
// "in front of the camera": a point behind a camera is recovered like any other (the robust layer
// can reject it).

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <ranges>
#include <span>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/core/result.hpp"
#include "mbk/core/scalar.hpp"
#include "mbk/linalg/gram_solvers.hpp"
#include "mbk/linalg/null_vector.hpp"
#include "mbk/triangulation/observation.hpp"

namespace mbk {

enum class triangulation_status {
  ok,
  too_few_views,  ///< fewer than 2 usable views
  degenerate,     ///< the views do not determine a unique finite point
  not_finite,     ///< NaN or infinity in the projections or observations that were used
};

template <RealScalar T>
using triangulation_result = result<Vec3<T>, triangulation_status>;

/// Writes the two DLT rows of one view into rows `row` and `row + 1` of A.
template <RealScalar T, class Derived>
void set_dlt_rows(Eigen::MatrixBase<Derived>& A, index_t row, const Mat34<T>& P, T x, T y, T weight) {
  A.row(row) = weight * (P.row(0) - x * P.row(2));
  A.row(row + 1) = weight * (P.row(1) - y * P.row(2));
}

/// The point of a DLT matrix A (2 rows per view) found by `solver`.
template <RealScalar T, linalg::NullVectorSolver<T> Solver>
[[nodiscard]] triangulation_result<T> solve_dlt(const linalg::rows_x4_cref<T>& A, Solver& solver) {
  constexpr T eps = std::numeric_limits<T>::epsilon();
  const Vec3<T> nan3 = Vec3<T>::Constant(missing<T>());
  if (A.rows() < 4) return {nan3, triangulation_status::too_few_views};
  const linalg::null_vector_result<T> nv = solver.solve(A);
  if (!nv.ok()) return {nan3, triangulation_status::not_finite};
  const Vec4<T>& v = nv.value.vector;
  // Numerical rank < 3 (a two-dimensional null space: the point is not determined), or the
  // solution at infinity.
  using std::abs;
  if (nv.value.rank_deficient || !(abs(v[3]) > T(8) * eps)) return {nan3, triangulation_status::degenerate};
  const Vec3<T> X = v.template head<3>() / v[3];
  if (!X.allFinite()) return {nan3, triangulation_status::not_finite};
  return {X, triangulation_status::ok};
}

/// Buffers of repeated DLT solves: no allocation per point once sized for the largest view count.
template <RealScalar T, linalg::NullVectorSolver<T> Solver = linalg::gram_inverse_solver<T>>
struct dlt_workspace {
  linalg::rows_x4<T> A;
  Solver solver{};

  explicit dlt_workspace(index_t max_views = 0) : A(2 * max_views, 4) {}
  void reserve_views(index_t views) {
    if (A.rows() < 2 * views) A.resize(2 * views, 4);
  }
};

/// Weighted DLT of one point: view c uses projections[c] and observations[c] when the
/// observation is usable (finite, confidence >= min_confidence and > 0; see observation.hpp).
template <RealScalar T, linalg::NullVectorSolver<T> Solver, std::ranges::random_access_range Projections,
          ObservationRange Observations>
  requires ProjectionSource<std::ranges::range_value_t<Projections>>
[[nodiscard]] triangulation_result<T> triangulate_weighted_dlt(const Projections& projections,
                                                               const Observations& observations,
                                                               dlt_workspace<T, Solver>& ws,
                                                               T min_confidence = T(0)) {
  const auto views = static_cast<index_t>(std::ranges::size(observations));
  MBK_EXPECTS(static_cast<index_t>(std::ranges::size(projections)) == views, "observations", views,
              "expected one observation per camera");
  ws.reserve_views(views);
  index_t rows = 0;
  for (index_t c = 0; c < views; ++c) {
    const observation2d<T> o = to_observation(observations[static_cast<std::size_t>(c)]);
    if (!usable(o, min_confidence)) continue;
    const Mat34<T> P = projection_matrix(projections[static_cast<std::size_t>(c)]).template cast<T>();
    set_dlt_rows<T>(ws.A, rows, P, o.x, o.y, o.confidence);
    rows += 2;
  }
  return solve_dlt<T>(ws.A.topRows(rows), ws.solver);
}

/// Convenience form with a default solver and its own (allocated) workspace.
template <std::ranges::random_access_range Projections, ObservationRange Observations,
          RealScalar T = typename observation_traits<std::ranges::range_value_t<Observations>>::scalar_type>
  requires ProjectionSource<std::ranges::range_value_t<Projections>>
[[nodiscard]] triangulation_result<T> triangulate_weighted_dlt(const Projections& projections,
                                                               const Observations& observations,
                                                               T min_confidence = T(0)) {
  dlt_workspace<T> ws(static_cast<index_t>(std::ranges::size(observations)));
  return triangulate_weighted_dlt<T>(projections, observations, ws, min_confidence);
}

}  // namespace mbk
