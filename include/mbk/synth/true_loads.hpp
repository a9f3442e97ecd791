#pragma once
// Ground-truth joint moments of a synthetic capture (synth/capture.hpp): inverse dynamics of the
// exact synthetic motion on the true subject's built-in model with de Leva (1996) mass properties
// for its mass (kinetics/builtin_inertia.hpp), with the same estimated ground reaction as the
// pipeline (kinetics/estimated_ground_reaction.hpp, calibrated on the capture's frames) and the
// box's mass in the hands while they hold it (synth/tasks.hpp box_held), via
// workload::analyse_motion_loads.
//
// Derivatives: the task curves are analytic but the pelvis translations are not (each frame the
// pelvis is moved until the lowest foot point touches the floor, synth/subject.hpp), so the
// motion is re-animated at `oversampling` x the capture rate and differentiated by central
// differences on that fine grid (kinetics::derivative_method::butterworth_central without a
// filter), evaluated at the capture's frames, which lie on the grid: the joint angles' derivatives
// are the analytic curves' to O(h^2 q'''), h = 1 / (oversampling fps). The pelvis translations
// alone are low-passed first (a 4th-order Butterworth run forward and backward, zero lag, at
// `translation_cutoff_hz`, 20 Hz):
// where the lowest foot point changes (heel to toe, one foot to the other) the vertical placement
// has a kink, a jump of its velocity, whose second difference is an impulse of height dv / h at
// one grid sample; the walk's 1.1 s cycle is exactly 33 frames at 30 fps, so such an impulse lands
// on the same capture frame every cycle (lumbar moments of 300 N m, hip adduction of 1000 N m
// where the smooth curves give 40). A rigid foot rolling over its lowest point is the
// generator's simplification, not a body's: real contact spreads the change over tens of ms. The
// filter's gain at the 6 Hz the pipeline keeps is 1 / (1 + (6 / 20)^8) = 1 - 7e-5.
//
// What is exact: in the pelvis-rooted tree the generalised forces of every coordinate distal to
// the pelvis other than the legs' are computed from the hands and head down and depend only on
// the motion and the segment parameters: the lumbar, neck, shoulder, elbow and wrist moments are
// exact (for these segment parameters and this motion, with the box). The hip, knee, ankle and pelvis moments
// depend on the ground reaction and so on the rule that splits the whole-body requirement between
// the feet (contact from foot height and speed, lever rule on the centre of pressure): they are
// the truth of that rule, not of a measured force plate. The box's weight is not in the estimated
// ground reaction (its momentum covers the body), so it stays in the pelvis residual forces.

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "mbk/core/error.hpp"
#include "mbk/core/storage.hpp"
#include "mbk/filter/butterworth.hpp"
#include "mbk/filter/filtfilt.hpp"
#include "mbk/kinetics/builtin_inertia.hpp"
#include "mbk/kinetics/coordinate_derivatives.hpp"
#include "mbk/synth/subject.hpp"
#include "mbk/synth/tasks.hpp"
#include "mbk/workload/motion_loads.hpp"

namespace mbk::synth {

struct true_loads_options {
  int oversampling = 10;  ///< fine grid = oversampling x the capture rate (at most 1000 Hz)
  double translation_cutoff_hz = 20.0;  ///< low-pass of the pelvis translations (<= 0: none)
  double box_mass = 10.0;  ///< kg, in the hands while they hold the box
};

struct true_loads {
  Storage moments;  ///< generalised forces at the capture's frames, OpenSim's columns
  std::optional<workload::lumbar_series> lumbar;
  std::vector<std::array<double, 2>> box_held;  ///< the intervals with the box in the hands
  double fine_rate_hz = 0;
};

/// The intervals [t0, t1] of `times` (sorted) at which the box is held.
[[nodiscard]] inline std::vector<std::array<double, 2>> box_intervals(task t, std::span<const double> times) {
  std::vector<std::array<double, 2>> out;
  bool open = false;
  for (const double x : times) {
    const bool held = box_held(t, x);
    if (held && !open) out.push_back({x, x});
    if (held) out.back()[1] = x;
    open = held;
  }
  return out;
}

/// The ground truth of the file comment for a capture of `activity` by `subject` at `fps` for
/// `duration` s (the options the capture was made with).
[[nodiscard]] inline true_loads compute_true_loads(task activity, const subject_options& subject, double fps, double duration,
                                                   const true_loads_options& o = {}) {
  MBK_EXPECTS(o.oversampling >= 1, "oversampling", o.oversampling, "expected >= 1");
  MBK_EXPECTS(o.box_mass >= 0, "box mass", o.box_mass, "expected >= 0 kg");
  const double fine = std::min(1000.0, fps * o.oversampling);
  const int k = std::max(1, static_cast<int>(std::floor(fine / fps + 1e-9)));
  const Storage coarse = task_motion(activity, fps, duration);  // its times are the capture's
  // The tasks repeat one cycle, so the fine motion starts a cycle early and ends a cycle late (when
  // a cycle is a whole number of fine samples): the translation filter's ends, and the one-sided
  // differences there, fall outside the capture.
  const double fine_rate = fps * k, cycle = task_period(activity) * fine_rate;
  const index_t pad = std::abs(cycle - std::round(cycle)) < 1e-6 ? static_cast<index_t>(std::lround(cycle)) : 0;
  const double lead = double(pad) / fine_rate;
  subject_motion dense = animate_subject(subject, task_motion(activity, fine_rate, duration + 2 * lead), activity != task::walk);
  for (double& t : dense.times) t -= lead;
  const auto model = kinetics::builtin_model_with_inertia({subject.stature, subject.sex}, subject.mass);
  MBK_EXPECTS(dense.q.cols() == model.num_coordinates(), "true motion coordinates", dense.q.cols(),
              "expected the built-in model's coordinates");
  MatXRowMajor<double> q = dense.q;
  if (o.translation_cutoff_hz > 0 && o.translation_cutoff_hz < 0.5 * fine_rate) {
    const auto sos = butter_sos<double>(4, o.translation_cutoff_hz, filter_band::lowpass, fine_rate);
    for (const char* c : {"pelvis_tx", "pelvis_ty", "pelvis_tz"}) {
      VecX<double> column = q.col(*model.find_coordinate(c));
      sosfiltfilt_in_place(sos, column);
      q.col(*model.find_coordinate(c)) = column;
    }
  }
  kinetics::derivative_options d;
  d.method = kinetics::derivative_method::butterworth_central;
  d.cutoff = 0;  // no filter on the angles: the exact curves
  const std::vector<double> ones(static_cast<std::size_t>(q.cols()), 1.0);
  const kinetics::coordinate_trajectories traj(dense.times, q, ones, d);
  // The capture's frames, snapped to the fine grid ((pad + k f) / (k fps) - lead may differ from
  // f / fps by an ulp).
  std::vector<double> frames(coarse.times().size());
  for (std::size_t f = 0; f < frames.size(); ++f)
    frames[f] = dense.times[std::min(dense.times.size() - 1, static_cast<std::size_t>(pad) + f * std::size_t(k))];

  true_loads r;
  r.fine_rate_hz = fine_rate;
  workload::motion_load_options lo;
  lo.estimate_ground_reaction = true;
  lo.lumbar_joint = model.find_joint("torso");
  if (task_box(activity).used && o.box_mass > 0) {
    r.box_held = box_intervals(activity, frames);
    lo.carriers = {*model.find_body("hand_r"), *model.find_body("hand_l")};
    lo.carried_mass = o.box_mass;
    lo.carried_during = r.box_held;
  }
  auto a = workload::analyse_motion_loads(model, traj, frames, lo);
  // Back to the capture's times exactly (the ground truth's other files use f / fps).
  for (std::size_t f = 0; f < frames.size(); ++f) a.forces.times()[f] = coarse.times()[f];
  r.moments = std::move(a.forces);
  r.lumbar = std::move(a.lumbar);
  return r;
}

}  // namespace mbk::synth
