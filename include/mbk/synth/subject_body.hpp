#pragma once
// The synthetic subject's body surface: the built-in procedural body (body/procedural_body.hpp) of
// the subject's stature and sex, with the girth at which it weighs the subject's mass (the
// ground truth's anthropometry, io/synthetic_trial.hpp), posed frame by frame by the subject's
// kinematic motion (body/kinematic_pose.hpp). It is what the silhouette masks show, so that they
// carry the subject's girth (the capsule body of synth/subject.hpp, whose radii are fixed
// fractions of stature, still decides keypoint visibility). Its skin covers the surface landmarks
// (procedural_options::cover_landmarks): the keypoints Nose and *Heel are the kinematic model's
// markers on the tables' landmarks, which the default body's smooth surface leaves 7-10 mm
// outside its skin, so that a side camera saw them visible but off the mask.

#include <cmath>
#include <optional>

#include "mbk/anthropometry/procedural_measure.hpp"
#include "mbk/body/forward.hpp"
#include "mbk/body/kinematic_pose.hpp"
#include "mbk/core/eigen_types.hpp"
#include "mbk/core/frames.hpp"
#include "mbk/core/error.hpp"
#include "mbk/kinematics/forward_kinematics.hpp"
#include "mbk/synth/subject.hpp"

namespace mbk::synth {

/// The procedural shape of a subject: its stature and sex, and the girth that gives its mass under
/// the default weight model (an mbk::invalid_argument when no girth of the family does).
[[nodiscard]] inline body::procedural_shape subject_shape(const subject_options& s,
                                                          const anthropometry::procedural_measurer& pm) {
  const double girth = pm.girth_for_mass(s.stature, s.sex, s.mass);
  MBK_EXPECTS(std::isfinite(girth), "subject mass", s.mass, "expected a mass the procedural body can have at this stature");
  return {s.stature, girth, s.sex};
}

/// The subject's posed body mesh, frame by frame.
class subject_body {
 public:
  explicit subject_body(const subject_options& s)
      : model_(body::make_procedural_body<double>(covered())), shape_(subject_shape(s, pm_)),
        beta_(body::procedural_beta(shape_)), params_(model_), ws_(model_) {
    params_.beta = beta_;
  }

  [[nodiscard]] const body::body_model<double>& model() const noexcept { return model_; }
  [[nodiscard]] const body::procedural_shape& shape() const noexcept { return shape_; }

  /// Vertices (V x 3, calibration world, z up) of frame f of the motion.
  void pose(const subject_motion& sm, index_t f, RowsX3<double>& vertices) {
    if (!kws_) kws_.emplace(sm.model);
    kinematics::forward_kinematics(sm.model, *kws_, VecX<double>(sm.q.row(f).transpose()));
    const auto p = body::pose_from_kinematics(model_, beta_, sm.model, *kws_, zup_from_yup_rotation());
    params_.theta = p.theta;
    params_.translation = p.translation;
    vertices.resize(model_.vertices(), 3);
    body::forward(model_, params_, ws_, vertices);
  }

 private:
  [[nodiscard]] static body::procedural_options covered() {
    body::procedural_options o;
    o.cover_landmarks = true;
    return o;
  }

  anthropometry::procedural_measurer pm_;  ///< the default body: the girth of the subject's mass
  body::body_model<double> model_;         ///< the subject's surface (landmarks covered)
  body::procedural_shape shape_;
  VecX<double> beta_;
  body::body_parameters<double> params_;
  body::body_workspace<double> ws_;
  std::optional<kinematics::kinematics_workspace<double>> kws_;
};

}  // namespace mbk::synth
