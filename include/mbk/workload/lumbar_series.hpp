#pragma once
// The L5/S1 (or L4/L5) disc load over a motion: after each frame's inverse dynamics, the reaction
// of the lumbar joint on its child body (the upper body), expressed in that body's frame (x
// anterior, y along the spine, z right, as lumbar_load.hpp expects), goes through the
// single-equivalent-muscle model (lumbar_disc_load). The series keeps every frame and its peak
// compression, for reports (io/lumbar_report.hpp) and plots.

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/kinematics/model.hpp"
#include "mbk/kinetics/inverse_dynamics.hpp"
#include "mbk/workload/lumbar_load.hpp"

namespace mbk::workload {

struct lumbar_sample {
  double time = 0;
  lumbar_load load;
};

class lumbar_series {
 public:
  /// `joint`: the lumbar joint's index in `m` (its tree child is the upper body).
  lumbar_series(const kinematics::model& m, index_t joint, const lumbar_model& options = {})
      : joint_(joint), options_(options) {
    MBK_EXPECTS(joint >= 0 && joint < m.num_joints(), "lumbar joint", joint, "expected a joint index of the model");
    child_ = m.tree(joint).child;
  }

  [[nodiscard]] index_t joint() const noexcept { return joint_; }
  [[nodiscard]] const lumbar_model& options() const noexcept { return options_; }
  void reserve(std::size_t frames) { samples_.reserve(frames); }

  /// Adds the frame whose inverse dynamics is in `ws` (after inverse_dynamics_from_accelerations).
  void record(double time, const kinetics::dynamics_workspace<double>& ws) {
    const auto j = static_cast<std::size_t>(joint_);
    const auto& pose = ws.kinematics.body_pose[static_cast<std::size_t>(child_)];
    Matrix3d R;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) R(a, b) = pose.R(a, b).v;
    samples_.push_back({time, lumbar_disc_load(R.transpose() * ws.joint_force[j], R.transpose() * ws.joint_moment[j], options_)});
  }

  [[nodiscard]] const std::vector<lumbar_sample>& samples() const noexcept { return samples_; }

  /// The frame of the largest compression (NaN compression and time when there is none).
  [[nodiscard]] lumbar_sample peak() const {
    lumbar_sample best;
    best.time = best.load.compression = std::numeric_limits<double>::quiet_NaN();
    for (const auto& s : samples_)
      if (std::isfinite(s.load.compression) && !(s.load.compression <= best.load.compression)) best = s;
    return best;
  }

 private:
  index_t joint_ = 0, child_ = 0;
  lumbar_model options_;
  std::vector<lumbar_sample> samples_;
};

}  // namespace mbk::workload
