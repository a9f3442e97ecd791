#pragma once
// Robust triangulation of one keypoint from N calibrated views: likelihood threshold, weighted
// DLT, reprojection error, and exclusion of the cameras that disagree (the method's Sec. 3).
//
// 1. A view is usable when its observation is finite and its confidence >= likelihood_threshold
//    (and > 0). Below min_cameras usable views the point is missing (too_few_views).
// 2. A set S of cameras is scored by the weighted DLT of its views (weighted_dlt.hpp) and the
//    mean pixel distance between its observations and the reprojections of the point over S.
//    A set whose DLT fails scores +infinity.
// 3. Exclusion, strategy exhaustive (Pose2Sim's, reproduced exactly; triangulation.py,
//    triangulation_from_best_cameras): for k = 0, 1, 2, ... every combination of k cameras out of
//    *all* N (in itertools.combinations order) is removed from the usable set and the resulting
//    set scored; the lowest score of the level is kept (the first one on ties). Stop as soon as it
//    is <= max_reprojection_error_px, and before a level that would leave fewer than min_cameras
//    usable cameras. Combinations that remove an already unusable camera give a set of an earlier
//    level: it is not solved again, its score is reused (Pose2Sim solves it again; the result and
//    the tie order are the same). The cost is up to 2^N DLTs per point: fine for N <= 10, hours
//    for N = 16 (the reported Pose2Sim "hang").
//    Strategy greedy (for 10-30 cameras): from the usable set, while the score is over the
//    threshold and a camera can be spared, remove the camera whose removal gives the lowest
//    score. O(N^2) DLTs per point. It finds the same set as the exhaustive search whenever one bad
//    camera at a time explains the error (the common case: one occluded or mis-detected view).
// 4. If the best score is still over the threshold the point is missing (reprojection_error_too_
//    large); its error is NaN and cameras_excluded/cameras_used describe the best attempt.
//
// Reprojection: without undistortion, as Pose2Sim, through the undistorted projection matrices
// (x = P^0 X / P^2 X); Pose2Sim does not check depth, so neither does the default; with
// reject_behind_camera a set whose point lies at or behind one of its cameras scores +infinity.
// With undistort, observations are first undistorted (pinhole_camera::undistort_pixel, ideal
// pixels of the same K) and the DLT runs on those; the score is then measured in the original
// image, between the raw observation and the distorted projection of the point.
//
// cameras_excluded is Pose2Sim's count: N minus the cameras in the kept set (so it includes views
// dropped by the likelihood threshold), N when no triangulation was attempted.

#include <Eigen/Core>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <ranges>
#include <type_traits>
#include <utility>
#include <vector>

#include "mbk/camera/concepts.hpp"
#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/core/scalar.hpp"
#include "mbk/linalg/gram_solvers.hpp"
#include "mbk/linalg/null_vector.hpp"
#include "mbk/triangulation/observation.hpp"
#include "mbk/triangulation/weighted_dlt.hpp"

namespace mbk {

enum class exclusion_strategy {
  exhaustive,  ///< Pose2Sim's search over all combinations, level by level
  greedy,      ///< remove the worst camera one at a time
};

struct robust_triangulation_options {
  double likelihood_threshold = 0.3;        ///< views with a lower confidence are ignored
  double max_reprojection_error_px = 15.0;  ///< a point is kept when its mean error is <= this
  int min_cameras = 2;                      ///< fewest views a point may be triangulated from
  exclusion_strategy strategy = exclusion_strategy::exhaustive;
  bool undistort = false;             ///< undistort observations before the DLT
  bool reject_behind_camera = false;  ///< a point at or behind a camera it uses is rejected
};

enum class point_status {
  ok,
  too_few_views,                 ///< fewer than min_cameras usable views
  reprojection_error_too_large,  ///< no allowed camera set gives an error under the threshold
};

template <RealScalar T>
struct triangulated_point {
  Vec3<T> position = Vec3<T>::Constant(missing<T>());  ///< NaN unless status == ok
  T reprojection_error = missing<T>();                ///< mean pixel distance, NaN unless ok
  int cameras_excluded = 0;                           ///< Pose2Sim's count (see above)
  std::uint64_t cameras_used = 0;                     ///< bit c: camera c is in the kept set
  point_status status = point_status::too_few_views;

  [[nodiscard]] bool ok() const noexcept { return status == point_status::ok; }
};

/// A camera that can also undistort pixels (needed for robust_triangulation_options::undistort).
template <class C>
concept UndistortingCamera = CameraModel<C> && requires(const C& c, const Vec2<typename C::scalar_type>& q) {
  { c.undistort_pixel(q) } -> EigenFixedSize<2, 1>;
};

/// The model: cameras (copied), their projection matrices and the options. Immutable and
/// shareable between threads; each thread owns a workspace.
template <CameraModel Camera, linalg::NullVectorSolver<typename Camera::scalar_type> Solver =
                                  linalg::gram_inverse_solver<typename Camera::scalar_type>>
  requires RealScalar<typename Camera::scalar_type>
class robust_triangulator {
 public:
  using scalar_type = typename Camera::scalar_type;
  using T = scalar_type;
  using point_type = triangulated_point<T>;
  static constexpr index_t max_cameras = 64;  // camera sets are 64-bit masks

  /// Per-thread buffers (the data half of the model/data split).
  struct workspace {
    dlt_workspace<T, Solver> dlt;
    std::vector<Vec2<T>> dlt_pixel;    ///< per camera: the pixel the DLT uses
    std::vector<Vec2<T>> score_pixel;  ///< per camera: the pixel the error is measured against
    std::vector<T> weight;
    std::vector<int> combination;
    struct scored_set {
      std::uint64_t cameras;
      T error;
      Vec3<T> position;
    };
    std::vector<scored_set> scored;  ///< every set scored for the current point
  };

  template <std::ranges::random_access_range Cams>
    requires std::convertible_to<std::ranges::range_reference_t<Cams>, const Camera&>
  explicit robust_triangulator(const Cams& cams, robust_triangulation_options options = {})
      : options_(options) {
    for (const auto& c : cams) cameras_.push_back(c);
    MBK_EXPECTS(!cameras_.empty(), "cameras", 0, "expected at least one camera");
    MBK_EXPECTS(static_cast<index_t>(cameras_.size()) <= max_cameras, "cameras", cameras_.size(),
                "expected at most 64 cameras");
    MBK_EXPECTS(options.min_cameras >= 1, "min_cameras", options.min_cameras, "expected >= 1");
    MBK_EXPECTS(std::isfinite(options.likelihood_threshold), "likelihood_threshold", options.likelihood_threshold,
                "expected a finite threshold");
    MBK_EXPECTS(options.max_reprojection_error_px >= 0, "max_reprojection_error_px",
                options.max_reprojection_error_px, "expected a non-negative number of pixels");
    if constexpr (!UndistortingCamera<Camera>)
      MBK_EXPECTS(!options.undistort, "undistort", options.undistort, "the camera type cannot undistort pixels");
    for (const auto& c : cameras_) projections_.push_back(projection_matrix(c).template cast<T>());
  }

  [[nodiscard]] index_t cameras() const noexcept { return static_cast<index_t>(cameras_.size()); }
  [[nodiscard]] const robust_triangulation_options& options() const noexcept { return options_; }
  [[nodiscard]] const std::vector<Camera>& camera_models() const noexcept { return cameras_; }
  [[nodiscard]] const std::vector<Mat34<T>>& projections() const noexcept { return projections_; }

  [[nodiscard]] workspace make_workspace() const {
    workspace ws;
    const auto n = cameras_.size();
    ws.dlt.reserve_views(cameras());
    ws.dlt_pixel.resize(n);
    ws.score_pixel.resize(n);
    ws.weight.resize(n);
    ws.combination.reserve(n);
    return ws;
  }

  /// Triangulates one keypoint from its observation in every camera (camera order).
  template <ObservationRange Obs>
  [[nodiscard]] point_type triangulate(const Obs& observations, workspace& ws) const {
    const index_t n = cameras();
    MBK_EXPECTS(static_cast<index_t>(std::ranges::size(observations)) == n, "observations",
                std::ranges::size(observations), "expected one observation per camera");
    if (static_cast<index_t>(ws.weight.size()) != n) ws = make_workspace();
    ws.scored.clear();

    std::uint64_t usable_set = 0;
    for (index_t c = 0; c < n; ++c) {
      const auto o = to_observation(observations[static_cast<std::size_t>(c)]);
      const observation2d<T> obs{T(o.x), T(o.y), T(o.confidence)};
      if (!usable(obs, T(options_.likelihood_threshold))) continue;
      const auto ci = static_cast<std::size_t>(c);
      ws.score_pixel[ci] = Vec2<T>(obs.x, obs.y);
      ws.dlt_pixel[ci] = ws.score_pixel[ci];
      if constexpr (UndistortingCamera<Camera>)
        if (options_.undistort) ws.dlt_pixel[ci] = cameras_[ci].undistort_pixel(ws.score_pixel[ci]);
      ws.weight[ci] = obs.confidence;
      usable_set |= std::uint64_t{1} << c;
    }
    return options_.strategy == exclusion_strategy::exhaustive ? exhaustive(usable_set, ws) : greedy(usable_set, ws);
  }

  /// Score of the camera set S (a mask of usable cameras): the point and its mean reprojection
  /// error, +infinity when the DLT fails or (optionally) the point is behind a camera.
  [[nodiscard]] std::pair<T, Vec3<T>> score(std::uint64_t S, workspace& ws) const {
    constexpr T inf = std::numeric_limits<T>::infinity();
    index_t rows = 0;
    for (std::uint64_t m = S; m; m &= m - 1) {
      const auto c = static_cast<std::size_t>(std::countr_zero(m));
      set_dlt_rows<T>(ws.dlt.A, rows, projections_[c], ws.dlt_pixel[c].x(), ws.dlt_pixel[c].y(), ws.weight[c]);
      rows += 2;
    }
    const triangulation_result<T> r = solve_dlt<T>(ws.dlt.A.topRows(rows), ws.dlt.solver);
    if (!r.ok()) return {inf, r.value};
    const Vec4<T> Xh(r.value.x(), r.value.y(), r.value.z(), T(1));
    T sum = 0;
    for (std::uint64_t m = S; m; m &= m - 1) {
      const auto c = static_cast<std::size_t>(std::countr_zero(m));
      Vec2<T> q;
      if (distorted_scores()) {
        q = cameras_[c].project(r.value);  // NaN at or behind the camera
      } else {
        const T depth = projections_[c].row(2).dot(Xh);
        if (options_.reject_behind_camera && !(depth > T(0))) return {inf, r.value};
        q = Vec2<T>(projections_[c].row(0).dot(Xh) / depth, projections_[c].row(1).dot(Xh) / depth);
      }
      const T d = (q - ws.score_pixel[c]).norm();
      if (!std::isfinite(d)) return {inf, r.value};
      sum += d;
    }
    return {sum / T(std::popcount(S)), r.value};
  }

 private:
  [[nodiscard]] bool distorted_scores() const noexcept { return options_.undistort; }

  /// Scores S, recording it so that later levels can reuse it.
  std::pair<T, Vec3<T>> score_and_record(std::uint64_t S, workspace& ws) const {
    auto s = score(S, ws);
    ws.scored.push_back({S, s.first, s.second});
    return s;
  }
  [[nodiscard]] static std::pair<T, Vec3<T>> recorded(std::uint64_t S, const workspace& ws) {
    for (const auto& r : ws.scored)
      if (r.cameras == S) return {r.error, r.position};
    MBK_EXPECTS(false, "camera set", S, "internal error: set not scored at an earlier level");
    return {};
  }

  [[nodiscard]] point_type finish(bool attempted, std::uint64_t best_set, T best_error, const Vec3<T>& best_X) const {
    point_type p;
    const int n = static_cast<int>(cameras());
    if (!attempted) {
      p.cameras_excluded = n;
      p.status = point_status::too_few_views;
      return p;
    }
    p.cameras_used = best_set;
    p.cameras_excluded = n - std::popcount(best_set);
    if (best_error <= T(options_.max_reprojection_error_px)) {
      p.position = best_X;
      p.reprojection_error = best_error;
      p.status = point_status::ok;
    } else {
      p.status = point_status::reprojection_error_too_large;
    }
    return p;
  }

  [[nodiscard]] point_type exhaustive(std::uint64_t usable_set, workspace& ws) const {
    const int n = static_cast<int>(cameras());
    const int p = std::popcount(usable_set);
    const int unusable = n - p;
    const T threshold = T(options_.max_reprojection_error_px);
    bool attempted = false;
    std::uint64_t best_set = 0;
    T best_error = std::numeric_limits<T>::infinity();
    Vec3<T> best_X = Vec3<T>::Constant(missing<T>());
    for (int k = 0; n - k >= options_.min_cameras; ++k) {
      // Pose2Sim's stop rule: the level's most-excluding combination removes min(k, p) usable
      // cameras; if that leaves fewer than min_cameras usable ones, the level is not run.
      if (unusable + std::min(k, p) > n - options_.min_cameras) break;
      attempted = true;
      bool level_has_best = false;
      T level_error = std::numeric_limits<T>::infinity();
      std::uint64_t level_set = 0;
      Vec3<T> level_X = best_X;
      // Combinations of k out of n in lexicographic order (itertools.combinations).
      auto& idx = ws.combination;
      idx.resize(static_cast<std::size_t>(k));
      for (int i = 0; i < k; ++i) idx[static_cast<std::size_t>(i)] = i;
      while (true) {
        std::uint64_t removed = 0;
        for (int i : idx) removed |= std::uint64_t{1} << i;
        const std::uint64_t S = usable_set & ~removed;
        // Removing an unusable camera repeats a set of an earlier level: reuse its score.
        const auto [e, X] = (removed & ~usable_set) ? recorded(S, ws) : score_and_record(S, ws);
        if (!level_has_best || e < level_error) {  // strict: the first minimum wins, as np.nanargmin
          level_has_best = true;
          level_error = e;
          level_set = S;
          level_X = X;
        }
        // Next combination.
        int i = k - 1;
        while (i >= 0 && idx[static_cast<std::size_t>(i)] == n - k + i) --i;
        if (i < 0) break;
        ++idx[static_cast<std::size_t>(i)];
        for (int j = i + 1; j < k; ++j) idx[static_cast<std::size_t>(j)] = idx[static_cast<std::size_t>(j - 1)] + 1;
      }
      best_error = level_error;
      best_set = level_set;
      best_X = level_X;
      if (best_error <= threshold) break;
    }
    return finish(attempted, best_set, best_error, best_X);
  }

  [[nodiscard]] point_type greedy(std::uint64_t usable_set, workspace& ws) const {
    const T threshold = T(options_.max_reprojection_error_px);
    if (std::popcount(usable_set) < options_.min_cameras) return finish(false, 0, 0, {});
    std::uint64_t S = usable_set;
    auto [error, X] = score(S, ws);
    while (error > threshold && std::popcount(S) - 1 >= options_.min_cameras) {
      bool have = false;
      std::uint64_t best_set = 0;
      T best_error = std::numeric_limits<T>::infinity();
      Vec3<T> best_X = X;
      for (std::uint64_t m = S; m; m &= m - 1) {
        const std::uint64_t candidate = S & ~(m & (~m + 1));  // S without its lowest remaining camera in m
        const auto [e, Xc] = score(candidate, ws);
        if (!have || e < best_error) {
          have = true;
          best_error = e;
          best_set = candidate;
          best_X = Xc;
        }
      }
      S = best_set;
      error = best_error;
      X = best_X;
    }
    return finish(true, S, error, X);
  }

  robust_triangulation_options options_;
  std::vector<Camera> cameras_;
  std::vector<Mat34<T>> projections_;
};

/// Deduction guide: robust_triangulator(camera_set) uses the set's camera type.
template <std::ranges::random_access_range Cams>
robust_triangulator(const Cams&, robust_triangulation_options = {})
    -> robust_triangulator<std::remove_cvref_t<std::ranges::range_value_t<Cams>>>;

}  // namespace mbk
