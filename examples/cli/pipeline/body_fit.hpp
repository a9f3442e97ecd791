#pragma once
// The anthropometry stage's body fit to silhouettes (issue 11, section 2): when the project has
// masks, the procedural body's girth comes from them instead of the population prior.
//
//  1. Frames: `frames` frames spread over the trial among those with a mask in every camera and
//     every bound keypoint triangulated, each the one with the most confident 2D detections of
//     its stretch of the trial (the least occluded).
//  2. Pose: the procedural body of the pipeline's stature and sex (girth 0) fitted to those
//     frames' filtered 3D keypoints (body/fit.hpp; shape held, theta and translation per frame).
//  3. Shape: the girth fitted to the frames' masks with the poses held (body/silhouette_fit.hpp),
//     each view cropped to its mask (render/mask_crop.hpp).
//  4. Measurements of the fitted shape in the rest pose (anthropometry/procedural_measure.hpp),
//     hence the weight (volume x density).
//  5. The independent check: the visual hull's volume of the first fitted frame
//     (render/visual_hull.hpp, from the masks and cameras only) next to the fitted body's posed
//     volume in that frame. The hull contains the body, so hull / body >= 1 (about 1.1-1.3 with
//     four cameras: concavities no outline reveals stay filled); a fitted body larger than its
//     hull means the fit is wrong.

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mbk/anthropometry/procedural_measure.hpp"
#include "mbk/body/fit.hpp"
#include "mbk/body/fit_trajectory.hpp"
#include "mbk/body/keypoint_map.hpp"
#include "mbk/body/silhouette_fit.hpp"
#include "mbk/camera/camera_set.hpp"
#include "mbk/core/frames.hpp"
#include "mbk/core/keypoints.hpp"
#include "mbk/core/length_units.hpp"
#include "mbk/core/marker_trajectory.hpp"
#include "mbk/io/mask_trial.hpp"
#include "mbk/mesh/mass_properties.hpp"
#include "mbk/render/mask_crop.hpp"
#include "mbk/render/visual_hull.hpp"

namespace mbk::pipeline {

struct silhouette_body_options {
  int frames = 4;               ///< frames whose silhouettes are fitted
  double loss_scale_px = 4;     ///< Huber scale of the outline distance (pixels)
  int crop_margin_px = 24;      ///< margin of the crop around each mask (pixels)
  bool visual_hull = true;      ///< compute the visual-hull check
  double hull_cell_m = 0.02;    ///< coarse voxel of the hull (m)
  int hull_refinements = 2;     ///< splits of the mixed voxels (cell / 4 with 2)
  bool fit_sex = false;         ///< fit the sex parameter with the girth (when it is not known)
  int sex_passes = 3;           ///< re-linearisations of the bilinear (girth, sex) family
};

struct silhouette_frame_report {
  index_t frame = 0;                   ///< row of the trajectory
  double fitted_volume_m3 = NAN;       ///< the fitted body in this frame's pose
  double hull_volume_m3 = NAN;         ///< visual hull of the masks (NaN when not computed)
  double keypoint_rms_m = NAN;         ///< of the pose fit
  std::vector<double> iou;             ///< per camera, rendered fitted body vs mask
};

struct silhouette_body_result {
  body::procedural_shape shape;         ///< stature and sex given, girth fitted
  body::silhouette_fit_result fit;
  anthropometry::measurements measurements;
  std::vector<silhouette_frame_report> frames;
  std::vector<std::string> notes;
};

namespace detail::silhouette_body {

/// Rows of `t` with every bound keypoint present and a mask in every camera; of those, `count`
/// spread over the trial: in each of `count` equal stretches, the frame whose keypoints have the
/// most confident views (occluded keypoints, by the body itself or by a handled object, are the
/// ones the detector misses, and an occluder also cuts the subject's mask).
[[nodiscard]] inline std::vector<index_t> choose_frames(const MarkerTrajectory& t, const std::vector<body::keypoint_binding>& b,
                                                        const io::mask_trial& masks, const Keypoints2D& detections,
                                                        double min_confidence, index_t first_frame, int count) {
  std::vector<index_t> candidates;
  for (index_t f = 0; f < t.frames(); ++f) {
    bool ok = true;
    for (const auto& k : b) ok = ok && t.frame(f).row(k.keypoint).allFinite();
    for (index_t c = 0; ok && c < masks.cameras(); ++c) ok = masks.has(c, first_frame + f);
    if (ok) candidates.push_back(f);
  }
  const auto confident_views = [&](index_t f) {
    index_t n = 0;
    if (f >= detections.frames()) return n;
    for (index_t c = 0; c < detections.cameras(); ++c)
      for (index_t k = 0; k < detections.keypoints(); ++k)
        n += detections.present(c, f, k) && detections.at(c, f, k).z() >= min_confidence;
    return n;
  };
  std::vector<index_t> out;
  const auto n = std::min<index_t>(count, static_cast<index_t>(candidates.size()));
  for (index_t i = 0; i < n; ++i) {
    const auto lo = static_cast<std::size_t>(i * static_cast<index_t>(candidates.size()) / n);
    const auto hi = static_cast<std::size_t>((i + 1) * static_cast<index_t>(candidates.size()) / n);
    index_t best = candidates[lo], best_views = confident_views(best);
    for (std::size_t j = lo + 1; j < hi; ++j)
      if (const index_t v = confident_views(candidates[j]); v > best_views) {
        best = candidates[j];
        best_views = v;
      }
    out.push_back(best);
  }
  return out;
}

}  // namespace detail::silhouette_body

/// The stage (see the file comment). `markers`: the filtered 3D keypoints (OpenSim's y-up frame,
/// BODY_25B names), row f being frame number first_frame + f of the masks and frame f of
/// `detections` (the 2D keypoints, for the frame choice; views at or above `min_confidence` count). nullopt with a note in
/// `why` when no frame can be fitted.
[[nodiscard]] inline std::optional<silhouette_body_result> fit_body_to_silhouettes(
    const body::body_model<double>& model, const anthropometry::procedural_measurer& pm, const CameraSet& cams,
    const io::mask_trial& masks, const Keypoints2D& detections, double min_confidence, const MarkerTrajectory& markers,
    index_t first_frame, double stature, double sex,
    const silhouette_body_options& o, std::string& why) {
  namespace D = detail::silhouette_body;
  const auto bindings = body::bind_keypoints(model, std::span<const std::string>(markers.marker_names()),
                                             std::span(body::body_25b_on_procedural));
  if (bindings.size() < 6) {
    why = "fewer than 6 keypoints bind to the body model";
    return std::nullopt;
  }
  const auto rows = D::choose_frames(markers, bindings, masks, detections, min_confidence, first_frame, o.frames);
  if (rows.empty()) {
    why = "no frame has a mask in every camera and every keypoint triangulated";
    return std::nullopt;
  }
  // 2. Poses: keypoints in the calibration world (z up), metres.
  const double unit = metres_per_length_unit(markers.units());
  MatXRowMajor<double> y(static_cast<index_t>(rows.size()), markers.channels());
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (index_t k = 0; k < markers.markers(); ++k)
      y.row(static_cast<index_t>(i)).segment<3>(3 * k) =
          unit * zup_from_yup(Vec3<double>(markers.frame(rows[i]).row(k).transpose())).transpose();
  const body::procedural_shape prior{stature, 0.0, sex};
  body::fit_options fo;
  fo.fit_shape = false;
  fo.initial_beta = body::procedural_beta(prior);
  // The joints the built-in kinematic model does not have (its torso, head and feet are single
  // bodies) are held straight, so that the trunk bends where the kinematic model bends it.
  const index_t K = model.joints();
  fo.theta_lower = VecX<double>::Constant(3 * K, -std::numeric_limits<double>::infinity());
  fo.theta_upper = VecX<double>::Constant(3 * K, std::numeric_limits<double>::infinity());
  for (const char* rigid : {"thorax", "head", "mtp_r", "mtp_l"})
    if (const index_t k = model.joint_index(rigid); k >= 0) fo.theta_lower.segment<3>(3 * k).setZero(), fo.theta_upper.segment<3>(3 * k).setZero();
  const auto posed = body::fit(model, bindings, y, nullptr, fo);

  // 3. Views: each selected frame's masks, cropped.
  std::vector<std::vector<render::cropped_view<Camera>>> crops;
  std::vector<index_t> fitted_rows;
  std::vector<body::silhouette_frame<Camera>> frames;
  silhouette_body_result res;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (!posed.frame_fitted[i]) continue;
    auto& views = crops.emplace_back();
    for (index_t c = 0; c < masks.cameras(); ++c)
      if (auto v = render::crop_to_mask(cams[static_cast<std::size_t>(c)], masks.read(c, first_frame + rows[i]), o.crop_margin_px))
        views.push_back(std::move(*v));
    if (views.empty()) {
      crops.pop_back();
      continue;
    }
    fitted_rows.push_back(static_cast<index_t>(i));
  }
  if (fitted_rows.empty()) {
    why = "the keypoint fit failed on every selected frame, or their masks are empty";
    return std::nullopt;
  }
  for (std::size_t j = 0; j < fitted_rows.size(); ++j) {
    const index_t i = fitted_rows[j];
    body::silhouette_frame<Camera> f;
    f.theta = posed.thetas.row(i).transpose();
    f.translation = posed.translations.row(i).transpose();
    for (const auto& v : crops[j]) f.views.push_back({&v.camera, &v.mask});
    frames.push_back(std::move(f));
  }
  body::silhouette_fit_options so;
  so.loss_scale = o.loss_scale_px;
  // The girth, and the sex when it is not given: beta is bilinear in (g, s) (body/procedural_body.hpp:
  // beta = (H - H_ref, H g, H s, H g s)), so the directions d beta / d g = H (0, 1, 0, s) and
  // d beta / d s = H (0, 0, 1, g) are re-linearised at each pass's result.
  res.shape = {stature, 0.0, sex};
  const int passes = o.fit_sex ? o.sex_passes : 1;
  for (int pass = 0; pass < passes; ++pass) {
    const double g = res.shape.girth, x = res.shape.sex;
    so.initial_beta = body::procedural_beta(res.shape);
    so.shape_basis = MatX<double>::Zero(4, o.fit_sex ? 2 : 1);
    so.shape_basis.col(0) << 0, stature, 0, stature * x;
    if (o.fit_sex) so.shape_basis.col(1) << 0, 0, stature, stature * g;
    res.fit = body::fit_silhouettes(model, std::span<const body::silhouette_frame<Camera>>(frames), so);
    if (res.fit.status == body::silhouette_fit_status::no_outline || res.fit.status == body::silhouette_fit_status::solve_failed) {
      why = std::string("the silhouette fit failed (") +
            (res.fit.status == body::silhouette_fit_status::no_outline ? "no outline in view" : "solve failed") + ")";
      return std::nullopt;
    }
    res.shape.girth = g + res.fit.z[0];
    if (o.fit_sex) res.shape.sex = std::clamp(x + res.fit.z[1], -1.0, 1.0);
  }
  res.fit.beta = body::procedural_beta(res.shape);  // the family's own beta (the fit's is its linearisation)
  // 4. Measurements of the fitted shape (rest pose).
  res.measurements = pm.measure_shape(res.shape);

  // 5. Per frame: the fitted body's posed volume (and on the first, the visual hull of the masks).
  body::body_workspace<double> ws(model);
  body::body_parameters<double> p(model);
  p.beta = res.fit.beta;
  RowsX3<double> v(model.vertices(), 3);
  std::size_t view_index = 0;
  for (std::size_t j = 0; j < frames.size(); ++j) {
    silhouette_frame_report r;
    r.frame = rows[static_cast<std::size_t>(fitted_rows[j])];
    p.theta = frames[j].theta;
    p.translation = frames[j].translation;
    body::forward(model, p, ws, v);
    r.fitted_volume_m3 = mesh::mass_properties(v.rowwise(), model.faces.rowwise(), mesh::assume_closed).volume;
    double s2 = 0;
    int n = 0;
    for (index_t k = 0; k < posed.residuals.cols(); ++k)
      if (std::isfinite(posed.residuals(fitted_rows[j], k))) {
        s2 += posed.residuals(fitted_rows[j], k) * posed.residuals(fitted_rows[j], k);
        ++n;
      }
    r.keypoint_rms_m = n ? std::sqrt(s2 / n) : NAN;
    for (std::size_t c = 0; c < frames[j].views.size() && view_index < res.fit.iou.size(); ++c) r.iou.push_back(res.fit.iou[view_index++]);
    if (o.visual_hull && j == 0) {  // one frame: the hull costs as much as the fit
      render::visual_hull_options ho;
      const Vec3<double> lo = v.colwise().minCoeff().transpose(), hi = v.colwise().maxCoeff().transpose();
      ho.box_min = lo - Vec3<double>::Constant(0.15);
      ho.box_max = hi + Vec3<double>::Constant(0.15);
      ho.cell = o.hull_cell_m;
      ho.refinements = o.hull_refinements;
      r.hull_volume_m3 = render::visual_hull_volume(std::span<const render::silhouette_view<Camera>>(frames[j].views), ho).volume_m3;
    }
    res.frames.push_back(std::move(r));
  }
  return res;
}

[[nodiscard]] inline const char* to_string(body::silhouette_fit_status s) noexcept {
  switch (s) {
    case body::silhouette_fit_status::ok: return "ok";
    case body::silhouette_fit_status::not_converged: return "not_converged";
    case body::silhouette_fit_status::no_outline: return "no_outline";
    case body::silhouette_fit_status::solve_failed: return "solve_failed";
  }
  return "?";
}

/// The fit's record for anthropometry.json: girth, status, per-frame posed volumes, IoU and the
/// visual-hull check (hull / fitted body volume on its frame, >= 1 when the fit is sound).
[[nodiscard]] inline nlohmann::json silhouette_json(const silhouette_body_result& r) {
  nlohmann::json j;
  j["girth"] = r.shape.girth;
  j["sex"] = r.shape.sex;
  j["status"] = to_string(r.fit.status);
  j["outline_rms_px"] = r.fit.rms_outline_px;
  j["outline_points"] = r.fit.outline_points;
  j["selections"] = r.fit.selections;
  double fitted = 0;
  for (const auto& f : r.frames) {
    nlohmann::json fj;
    fj["frame"] = f.frame;
    fj["fitted_volume_m3"] = f.fitted_volume_m3;
    fj["keypoint_rms_m"] = f.keypoint_rms_m;
    fj["iou"] = f.iou;
    fitted += f.fitted_volume_m3;
    if (std::isfinite(f.hull_volume_m3)) {
      // The check, on the frame it was computed on.
      fj["visual_hull_volume_m3"] = f.hull_volume_m3;
      j["visual_hull"] = {{"frame", f.frame}, {"visual_hull_volume_m3", f.hull_volume_m3},
                          {"fitted_volume_m3", f.fitted_volume_m3},
                          {"hull_to_body_volume_ratio", f.hull_volume_m3 / f.fitted_volume_m3}};
      j["hull_to_body_volume_ratio"] = f.hull_volume_m3 / f.fitted_volume_m3;
    }
    j["frames"].push_back(fj);
  }
  j["fitted_volume_m3"] = fitted / static_cast<double>(r.frames.size());
  return j;
}

}  // namespace mbk::pipeline
