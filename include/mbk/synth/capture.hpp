#pragma once
// A synthetic multi-camera capture with ground truth: the method's four cameras film the built-in
// subject doing a task; a detector model turns the exact views into OpenPose-like detections.
//
// Steps per frame: drive the model (synth/subject.hpp) -> the 25 BODY_25B keypoints in 3D (21
// model markers; eyes and ears from the body tables, fixed on the head) -> for every camera,
// render the capsule body and the box into a z-buffer (render/rasterizer.hpp) -> each keypoint's
// exact pixel and visibility (hidden by the body or the box, or outside the image) -> the
// silhouette mask (the subject's body surface, synth/subject_body.hpp: the procedural body of the
// subject's stature, sex and mass in the frame's pose, rendered with the box; its pixels not
// hidden by the box) -> the detector model
// (synth/detection_model.hpp) over the whole capture. Everything is a function of the options
// and the seed.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mbk/body/procedural_proportions.hpp"
#include "mbk/camera/camera_set.hpp"
#include "mbk/core/frames.hpp"
#include "mbk/core/image.hpp"
#include "mbk/core/keypoints.hpp"
#include "mbk/core/marker_trajectory.hpp"
#include "mbk/core/skeleton.hpp"
#include "mbk/render/rasterizer.hpp"
#include "mbk/synth/camera_rig.hpp"
#include "mbk/synth/detection_model.hpp"
#include "mbk/synth/subject.hpp"
#include "mbk/synth/subject_body.hpp"
#include "mbk/synth/tasks.hpp"

namespace mbk::synth {

struct capture_options {
  task activity = task::lift;
  std::uint64_t seed = 1;
  double fps = 30.0;
  double duration = 12.0;  ///< s
  subject_options subject;
  detection_options detection;
  camera_rig_options rig;
  bool render_masks = true;
  double box_mass = 10.0;  ///< kg: the handled box (tasks with a box), in the ground-truth loads
};

struct capture {
  capture(CameraSet cams, subject_motion sm) : cameras(std::move(cams)), motion(std::move(sm)) {}

  CameraSet cameras;
  subject_motion motion;  ///< model, coordinates and all model markers (OpenSim frame)
  box_track box;
  /// The 25 detector keypoints in 3D (detector order, OpenSim frame, m).
  MarkerTrajectory keypoints3d;
  ideal_views views;
  Keypoints2D detections;
};

/// Receives the silhouette mask of camera c in frame f (called once per view when masks are on).
using mask_sink = std::function<void(index_t camera, index_t frame, const gray_image& mask)>;

namespace detail::capture_impl {

/// The built-in model with the eye and ear landmarks of the tables added as head markers.
[[nodiscard]] inline kinematics::model with_face_markers(const kinematics::model& m, const subject_options& s) {
  namespace P = body::proportions;
  const auto head = m.find_body("head");
  MBK_EXPECTS(head.has_value(), "model", m.name(), "expected a body called head");
  kinematics::kinematics_workspace<double> ws(m);
  kinematics::forward_kinematics(m, ws, m.default_coordinates());
  const auto& pose = ws.body_pose[std::size_t(*head)];
  std::vector<kinematics::marker> markers = m.markers();
  const std::pair<const char*, P::landmark> face[] = {
      {"REye", P::landmark::eye_r}, {"LEye", P::landmark::eye_l}, {"REar", P::landmark::ear_r}, {"LEar", P::landmark::ear_l}};
  for (const auto& [name, l] : face) {
    if (m.find_marker(name)) continue;
    const auto p = P::landmark_position(P::index(l), s.sex);
    // Tables' body frame (x anterior, y left, z up) -> OpenSim (x, z, -y), as the built-in model.
    const Vec3<double> world = s.stature * Vec3<double>(p[0], p[2], -p[1]);
    markers.push_back({name, *head, pose.R.transpose() * (world - pose.p), false});
  }
  return m.with_markers(std::move(markers));
}

}  // namespace detail::capture_impl

/// Simulates the capture; masks (when options.render_masks) go to `masks` as they are rendered.
[[nodiscard]] inline capture simulate_capture(const capture_options& o, const mask_sink& masks = {}) {
  o.detection.validate();
  capture cap(method_camera_rig(o.rig),
              animate_subject(o.subject, task_motion(o.activity, o.fps, o.duration), o.activity != task::walk));
  cap.motion.model = detail::capture_impl::with_face_markers(cap.motion.model, o.subject);
  {  // recompute the markers with the face markers included
    kinematics::kinematics_workspace<double> ws(cap.motion.model);
    RowsX3<double> x;
    cap.motion.markers.resize(cap.motion.q.rows(), 3 * cap.motion.model.num_markers());
    for (index_t f = 0; f < cap.motion.q.rows(); ++f) {
      kinematics::forward_kinematics(cap.motion.model, ws, VecX<double>(cap.motion.q.row(f).transpose()));
      kinematics::marker_positions(cap.motion.model, ws, x);
      for (index_t k = 0; k < x.rows(); ++k) cap.motion.markers.row(f).segment<3>(3 * k) = x.row(k);
    }
  }
  cap.box = track_box(o.activity, cap.motion);

  const skeleton& skel = body_25b;
  std::vector<std::string> names;
  std::vector<index_t> marker_of;
  std::vector<double> margin;
  for (const auto& k : skel.keypoints) {
    names.emplace_back(k.name);
    marker_of.push_back(detail::subject::required_marker(cap.motion.model, k.name));
    margin.push_back(visibility_margin(k.name, o.subject.stature));
  }
  const index_t F = cap.motion.q.rows(), C = index_t(cap.cameras.size()), K = index_t(names.size());
  cap.keypoints3d = MarkerTrajectory(names, F, o.fps);
  for (index_t f = 0; f < F; ++f)
    for (index_t k = 0; k < K; ++k) cap.keypoints3d.frame(f).row(k) = cap.motion.marker(f, marker_of[std::size_t(k)]).transpose();

  cap.views = ideal_views(C, F, K);
  std::vector<render::depth_buffer> buffers(static_cast<std::size_t>(C));
  render::depth_buffer mask_buffer;
  mesh::triangle_mesh<double> body;
  std::optional<subject_body> surface;
  RowsX3<double> surface_vertices;
  if (o.render_masks && masks) surface.emplace(o.subject);
  for (index_t f = 0; f < F; ++f) {
    body.vertices.clear();
    body.faces.clear();
    for (const capsule& c : subject_capsules(cap.motion, f, o.subject.stature)) append_capsule(body, c);
    const auto box = box_mesh(cap.box, std::size_t(f));
    if (surface) surface->pose(cap.motion, f, surface_vertices);
    for (index_t c = 0; c < C; ++c) {
      const Camera& cam = cap.cameras[std::size_t(c)];
      auto& buf = buffers[std::size_t(c)];
      buf.reset(index_t(cam.image_size().x()), index_t(cam.image_size().y()));
      render::rasterize(cam, body.vertices, body.faces, 1, buf);
      if (!box.vertices.empty()) render::rasterize(cam, box.vertices, box.faces, 2, buf);
      for (index_t k = 0; k < K; ++k) {
        const Vec3<double> X = zup_from_yup(cap.keypoints3d.frame(f).row(k).transpose().eval());
        const std::size_t i = cap.views.index(c, f, k);
        const Vec2<double> q = cam.project(X);
        cap.views.pixels[2 * i] = q.x();
        cap.views.pixels[2 * i + 1] = q.y();
        // Hidden: behind a surface by more than the margin, or behind the box at any depth.
        bool seen = render::visible(cam, buf, X, margin[std::size_t(k)]);
        if (seen) seen = buf.label(index_t(std::lround(q.x())), index_t(std::lround(q.y()))) != 2;
        cap.views.visible[i] = seen ? 1 : 0;
      }
      if (surface) {
        mask_buffer.reset(index_t(cam.image_size().x()), index_t(cam.image_size().y()));
        render::rasterize(cam, surface_vertices.rowwise(), surface->model().faces.rowwise(), 1, mask_buffer);
        if (!box.vertices.empty()) render::rasterize(cam, box.vertices, box.faces, 2, mask_buffer);
        masks(c, f, mask_buffer.mask(1));
      }
    }
  }
  std::vector<std::pair<double, double>> sizes;
  for (const auto& cam : cap.cameras) sizes.emplace_back(cam.image_size().x(), cam.image_size().y());
  cap.detections = detect(cap.views, cap.cameras.names(), names, sizes, o.detection, o.seed);
  return cap;
}

}  // namespace mbk::synth
