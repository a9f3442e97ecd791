#pragma once
// The pelvis stage (issue 11): the pelvis tilt that the keypoints leave free, measured on the
// silhouettes.
//
// BODY_25B has no landmark on the pelvis besides the two hip joint centres, so the pelvis's tilt
// about the hip axis is seen only through the lumbar joint's short lever (a 2 deg tilt moves
// L5/S1 ~3.5 mm, less than the filtered keypoints' noise): IK splits the trunk's flexion between
// pelvis and lumbar spine by its priors, and the hip flexion (thigh relative to pelvis) inherits
// the split's error one for one. The body's outline does see it: tilting the pelvis forward with
// the trunk held swings the buttocks up and back and straightens the lower back in a side view
// (at 1.2 m a 5 deg tilt moves the buttock's outline ~1 cm, ~10 pixels).
//
// Per refined frame (every `frame_step`-th frame with masks): the profile of IK along the tilt,
// q(d) = argmin F(q) with pelvis_tilt held at q_IK + d (a coordinate task of weight
// `pin_weight`, the other coordinates re-solved from the IK solution, so the keypoints stay
// fitted), poses the body of the fitted shape (body/kinematic_pose.hpp) and its mean robust
// outline distance to the masks (body/silhouette_outline.hpp) is minimised over d. Only outline
// vertices the pelvis joint influences count (the rest barely moves along the profile and would
// only add the model's mismatch elsewhere), and each view's distances are taken relative to
// their median (a body a little too wide, or a dilated mask, would otherwise be absorbed by the
// tilt). Only views whose line of sight to the pelvis lies within `max_view_angle_deg` of the
// pelvis's lateral axis are used: the tilt turns the outline in their image plane, while a
// frontal view sees it edge-on (in the method's rig: the two lateral cameras; the same accuracy
// as all four at half the cost). The body's shape matters: a pelvis of the wrong sex's
// proportions biased the tilt by up to 3 deg on noise-free captures, which is why the
// anthropometry stage fits the sex parameter with the girth when it is not given. The search: a grid of
// 2 deg steps over +-search_deg, a parabola through the best grid point and its neighbours, then
// the outline re-selected there and the same on a 0.5 deg grid around it. The measured tilt of
// the refined frames (q_IK + d) is low-passed at its own least-risk cut-off (Stein's risk of the
// residual analysis, filter/residual_analysis.hpp, at the refined frames' rate: the
// measurement's noise has nothing to do with the keypoints'), interpolated linearly to every
// frame (held at the ends), and every frame is re-solved with its tilt held there. A frame whose best offset lies on the search's edge, or whose masks are
// missing, is left to the interpolation.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "mbk/body/body_model.hpp"
#include "mbk/body/forward.hpp"
#include "mbk/body/kinematic_pose.hpp"
#include "mbk/body/silhouette_outline.hpp"
#include "mbk/camera/camera_set.hpp"
#include "mbk/core/error.hpp"
#include "mbk/core/frames.hpp"
#include "mbk/core/length_units.hpp"
#include "mbk/core/marker_trajectory.hpp"
#include "mbk/io/mask_trial.hpp"
#include "mbk/kinematics/forward_kinematics.hpp"
#include "mbk/filter/butterworth.hpp"
#include "mbk/filter/filtfilt.hpp"
#include "mbk/filter/residual_analysis.hpp"
#include "mbk/kinematics/inverse_kinematics.hpp"
#include "mbk/render/distance_transform.hpp"
#include "mbk/interp/series.hpp"
#include "mbk/render/mask_crop.hpp"

namespace mbk::pipeline {

struct pelvis_tilt_options {
  int frame_step = 3;            ///< refine every n-th frame (the others are interpolated)
  double search_deg = 8;         ///< offsets searched: +- this around the IK tilt
  double pin_weight = 1.0;       ///< weight of the tilt task while it is held (IK units, m^2 / rad^2)
  double loss_scale_px = 4;      ///< Huber scale of the outline distance (pixels)
  double outline_band_px = 1.5;  ///< contour vertices within this of the rendered outline count
  int crop_margin_px = 24;       ///< margin of each view's crop around its mask
  int min_views = 1;             ///< views (with a mask, within max_view_angle_deg) a refined frame needs
  bool centre_views = true;      ///< each view's outline distances relative to their median
  /// Views used: those whose line of sight to the pelvis is within this of the pelvis's lateral
  /// axis (the tilt turns the outline in their image plane; a frontal view sees it edge-on).
  double max_view_angle_deg = 45;
  double frame_rate = 30;        ///< of the trajectory (Hz)
  bool smooth_tilt = true;       ///< low-pass the measured tilt at its least-risk cut-off
  double ik_robust_scale = 0;    ///< robust IK's Cauchy scale for the re-solves (kinematics::ik_options)
};

struct pelvis_tilt_result {
  MatXRowMajor<double> coordinates;   ///< the re-solved motion (radians, metres)
  std::vector<index_t> frames;        ///< refined frames (rows of the trajectory)
  std::vector<double> offset_deg;     ///< their measured offsets d (NaN: left to the interpolation)
  std::vector<double> applied_deg;    ///< d applied to every frame
  index_t measured = 0;               ///< refined frames with a measured offset
  double tilt_cutoff_hz = std::numeric_limits<double>::quiet_NaN();  ///< the smoothing's cut-off (NaN: none)
};

namespace detail::pelvis_tilt {

/// The offset minimising f over a grid of `step` spacing on [lo, hi], refined by the parabola
/// through the best point and its neighbours (the best point itself on the grid's edge: NaN).
template <class F>
[[nodiscard]] double grid_parabola(F&& f, double lo, double hi, double step) {
  std::vector<double> x, y;
  for (double d = lo; d <= hi + 1e-9; d += step) {
    x.push_back(d);
    y.push_back(f(d));
  }
  std::size_t best = 0;
  for (std::size_t i = 1; i < y.size(); ++i)
    if (y[i] < y[best]) best = i;
  if (!std::isfinite(y[best]) || best == 0 || best + 1 == y.size()) return std::numeric_limits<double>::quiet_NaN();
  // Vertex of the parabola through three equally spaced points.
  const double a = y[best - 1], b = y[best], c = y[best + 1], den = a - 2 * b + c;
  const double shift = den > 0 ? 0.5 * (a - c) / den : 0.0;
  return x[best] + std::clamp(shift, -0.5, 0.5) * step;
}

}  // namespace detail::pelvis_tilt

/// The stage (see the file comment). `tasks`: the IK tasks (any pelvis_tilt task is replaced by
/// the held one); `markers`: the trajectory IK solved (OpenSim's y-up frame), row f being frame
/// number first_frame + f of the masks; `q`: the IK solution (one row per frame); `beta`: the
/// fitted shape of `body` (the procedural body, posed by the built-in kinematic model `km`);
/// `weights`: IK's per-frame marker weights (frames x markers of `markers`), or null.
[[nodiscard]] inline pelvis_tilt_result resolve_pelvis_tilt(const kinematics::model& km, kinematics::ik_task_set tasks,
                                                     const MarkerTrajectory& markers, const MatXRowMajor<double>& q,
                                                     const body::body_model<double>& body, const VecX<double>& beta,
                                                     const CameraSet& cams,
                                                     const io::mask_trial& masks, index_t first_frame,
                                                     const pelvis_tilt_options& o,
                                                     const MatXRowMajor<double>* weights = nullptr) {
  namespace D = detail::pelvis_tilt;
  MBK_EXPECTS(o.frame_step >= 1 && o.search_deg > 0 && o.pin_weight > 0 && o.loss_scale_px > 0 && o.frame_rate > 0,
              "pelvis_tilt_options", o.frame_step,
              "expected frame_step >= 1, search_deg > 0, pin_weight > 0, loss_scale_px > 0, frame_rate > 0");
  MBK_EXPECTS(q.rows() == markers.frames() && q.cols() == km.num_coordinates(), "IK coordinates", q.rows(),
              "expected one row of the model's coordinates per trajectory frame");
  const auto tilt = km.find_coordinate("pelvis_tilt");
  MBK_EXPECTS(tilt.has_value(), "kinematic model", "pelvis_tilt", "expected a pelvis_tilt coordinate");
  std::erase_if(tasks.coordinates, [](const auto& t) { return t.name == "pelvis_tilt"; });
  tasks.coordinates.push_back({"pelvis_tilt", o.pin_weight, 0.0});
  const kinematics::ik_solver held(km, tasks, markers.marker_names());
  kinematics::ik_options io;
  io.align_root_first = false;
  io.robust_scale = o.ik_robust_scale;
  kinematics::ik_workspace w(held);
  kinematics::kinematics_workspace<double> kws(km);
  const double unit = metres_per_length_unit(markers.units());
  const double deg = std::numbers::pi / 180.0;
  const auto pelvis_body = km.find_body("pelvis");
  MBK_EXPECTS(pelvis_body.has_value(), "kinematic model", "pelvis", "expected a pelvis body");

  // The coordinates with the tilt held at q_f's + d, from q_f.
  const auto solve_held = [&](index_t f, double d_deg) -> bool {
    const VecX<double> qf = q.row(f).transpose();
    const auto s = held.with_coordinate_target(*tilt, qf[*tilt] + d_deg * deg);
    w.p = s.parameters_from_coordinates(qf);
    w.solved_once = true;
    if (weights) w.observation_weights = weights->row(f).transpose();
    const RowsX3<double> obs = markers.frame(f) * unit;
    const auto rep = kinematics::solve_frame(s, w, obs, io);
    return rep.status == kinematics::ik_status::ok || rep.status == kinematics::ik_status::not_converged;
  };

  const Mat3<double> W = zup_from_yup_rotation();  // OpenSim (y up) -> calibration world (z up)
  body::body_workspace<double> bws(body);
  body::body_parameters<double> bp(body);
  bp.beta = beta;
  RowsX3<double> verts(body.vertices(), 3);
  const auto pose_body = [&](const VecX<double>& coords) {
    kinematics::forward_kinematics(km, kws, coords);
    const auto pose = body::pose_from_kinematics(body, bp.beta, km, kws, W);
    bp.theta = pose.theta;
    bp.translation = pose.translation;
    body::forward(body, bp, bws, verts);
  };

  pelvis_tilt_result res;
  res.coordinates = q;

  const auto edges = body::mesh_edges(body.faces);
  body::view_projection proj;
  std::vector<std::uint8_t> mark;
  std::vector<body::outline_point> points;
  body::outline_cost_workspace cost_ws;
  const index_t frames = markers.frames();
  // The vertices the tilt moves: those the pelvis joint influences (the rest stays put along the
  // profile, up to the re-solved coordinates' small changes, and would only add model mismatch).
  std::vector<std::uint8_t> moved(static_cast<std::size_t>(body.vertices()), 0);
  const index_t pelvis_joint = body.joint_index("pelvis");
  MBK_EXPECTS(pelvis_joint >= 0, "body model", "pelvis", "expected a pelvis joint");
  const auto& sk = body.weights;
  for (index_t v = 0; v < body.vertices(); ++v)
    for (index_t i = sk.offsets[static_cast<std::size_t>(v)]; i < sk.offsets[static_cast<std::size_t>(v) + 1]; ++i)
      if (sk.joints[static_cast<std::size_t>(i)] == pelvis_joint && sk.weights[static_cast<std::size_t>(i)] > 0)
        moved[static_cast<std::size_t>(v)] = 1;
  for (index_t f = 0; f < frames; f += o.frame_step) {
    res.frames.push_back(f);
    res.offset_deg.push_back(std::numeric_limits<double>::quiet_NaN());
    if (!q.row(f).allFinite()) continue;
    std::vector<render::cropped_view<Camera>> crops;
    kinematics::forward_kinematics(km, kws, VecX<double>(q.row(f).transpose()));
    const auto& pelvis_pose = kws.body_pose[static_cast<std::size_t>(*pelvis_body)];
    const Vec3<double> lateral = W * pelvis_pose.R.col(2), centre = W * pelvis_pose.p;
    const auto sees_tilt = [&](index_t c) {
      const Vec3<double> sight = (centre - cams[static_cast<std::size_t>(c)].position()).normalized();
      return std::abs(sight.dot(lateral)) >= std::cos(o.max_view_angle_deg * deg) - 1e-12;
    };
    for (index_t c = 0; c < masks.cameras(); ++c)
      if (masks.has(c, first_frame + f) && sees_tilt(c))
        if (auto v = render::crop_to_mask(cams[static_cast<std::size_t>(c)], masks.read(c, first_frame + f), o.crop_margin_px))
          crops.push_back(std::move(*v));
    if (static_cast<int>(crops.size()) < o.min_views) continue;
    std::vector<render::float_image> sdf;
    for (const auto& v : crops) sdf.push_back(render::signed_distance(v.mask));
    std::vector<body::outline_view<Camera>> views;
    for (std::size_t i = 0; i < crops.size(); ++i) views.push_back({&crops[i].camera, &sdf[i]});
    const auto select_at = [&](double d) {
      points.clear();
      if (!solve_held(f, d)) return;
      pose_body(w.q);
      for (std::size_t i = 0; i < crops.size(); ++i)
        body::select_outline(crops[i].camera, verts, body.faces, edges, o.outline_band_px, 0, static_cast<index_t>(i), proj, mark,
                             points);
      std::erase_if(points, [&](const body::outline_point& p) { return !moved[static_cast<std::size_t>(p.vertex)]; });
    };
    const auto cost = [&](double d) {
      if (!solve_held(f, d)) return std::numeric_limits<double>::infinity();
      pose_body(w.q);
      return body::mean_outline_cost(points, verts, std::span<const body::outline_view<Camera>>(views), body::robust_loss::huber,
                                     o.loss_scale_px, o.centre_views, cost_ws);
    };
    select_at(0.0);
    if (points.empty()) continue;
    const double coarse = D::grid_parabola(cost, -o.search_deg, o.search_deg, 2.0);
    if (!std::isfinite(coarse)) continue;
    select_at(coarse);
    if (points.empty()) continue;
    const double fine = D::grid_parabola(cost, coarse - 1.5, coarse + 1.5, 0.5);
    if (std::isfinite(fine) && std::abs(fine) < o.search_deg) {
      res.offset_deg.back() = fine;
      ++res.measured;
    }
  }

  // The measured tilt of the refined frames (IK's + d), smoothed at its own least-risk cut-off
  // (filter/residual_analysis.hpp over the refined frames' rate: the measurement's noise is not
  // the motion's), then interpolated linearly to every frame (held beyond the first and last).
  const double rate = o.frame_rate / o.frame_step;
  MatX<double> measured(static_cast<index_t>(res.frames.size()), 1);
  for (std::size_t i = 0; i < res.frames.size(); ++i)
    measured(static_cast<index_t>(i), 0) = q(res.frames[i], *tilt) / deg + res.offset_deg[i];  // NaN when not measured
  if (o.smooth_tilt && rate > 2.0) {
    residual_analysis_options ro;
    ro.min_hz = 0.25;
    ro.step_hz = 0.25;
    ro.max_hz = 0.45 * rate;
    const auto analysis = residual_analysis(measured, rate, ro);
    if (analysis.found) {
      res.tilt_cutoff_hz = analysis.least_risk_cutoff_hz;
      (void)sosfiltfilt_segments_in_place(butter_sos<double>(ro.order / 2, res.tilt_cutoff_hz, filter_band::lowpass, rate), measured);
    }
  }
  MatXRowMajor<double> tilt_deg = MatXRowMajor<double>::Constant(frames, 1, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < res.frames.size(); ++i) tilt_deg(res.frames[i], 0) = measured(static_cast<index_t>(i), 0);
  res.applied_deg.assign(static_cast<std::size_t>(frames), 0.0);
  std::vector<double> frame_index(static_cast<std::size_t>(frames));
  for (index_t f = 0; f < frames; ++f) frame_index[static_cast<std::size_t>(f)] = static_cast<double>(f);
  if (!tilt_deg.array().isFinite().any()) return res;  // no frame measured
  (void)fill_incomplete_rows_linearly(std::span<const double>(frame_index), tilt_deg);
  for (index_t f = 0; f < frames; ++f) {
    if (!q.row(f).allFinite()) continue;
    const double d = tilt_deg(f, 0) - q(f, *tilt) / deg;
    res.applied_deg[static_cast<std::size_t>(f)] = d;
    if (solve_held(f, d)) res.coordinates.row(f) = w.q.transpose();
  }
  return res;
}

}  // namespace mbk::pipeline
