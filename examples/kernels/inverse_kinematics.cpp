// Inverse kinematics (mbk/kinematics/inverse_kinematics.hpp, OpenSim's objective): a planar
// two-link arm (shoulder and elbow pins about z, 0.30 m and 0.25 m links) with markers on the
// elbow and the wrist; markers placed at known joint angles are tracked back to those angles.
#include <cmath>
#include <cstdio>

#include "mbk/kinematics/inverse_kinematics.hpp"

namespace K = mbk::kinematics;

int main() {
  K::model_definition d;
  const auto upper = d.add_body({"upper_arm", 2.0}), fore = d.add_body({"forearm", 1.5});
  const auto shoulder = d.add_coordinate({"shoulder_flex"}), elbow = d.add_coordinate({"elbow_flex"});
  d.add_joint({"shoulder", K::joint_type::pin, 0, {}, upper, {}, K::joint_axes(K::joint_type::pin, {shoulder}), {shoulder}});
  K::rigid_transform<double> at_elbow;
  at_elbow.p = {0.30, 0.0, 0.0};
  d.add_joint({"elbow", K::joint_type::pin, upper, at_elbow, fore, {}, K::joint_axes(K::joint_type::pin, {elbow}), {elbow}});
  d.add_marker({"ELB", upper, {0.30, 0.0, 0.0}});
  d.add_marker({"WRI", fore, {0.25, 0.0, 0.0}});
  const K::model model(d);

  const double a = 0.6, b = 0.9;  // the pose to recover, radians
  mbk::RowsX3<double> observed(2, 3);
  observed.row(0) << 0.30 * std::cos(a), 0.30 * std::sin(a), 0.0;
  observed.row(1) = observed.row(0) + mbk::RowsX3<double>{{0.25 * std::cos(a + b), 0.25 * std::sin(a + b), 0.0}};
  const K::ik_solver solver(model, K::all_markers_task_set(model), {"ELB", "WRI"});
  K::ik_workspace ws(solver);
  K::ik_options options;
  options.stillness = 0;     // the markers determine both angles
  options.accuracy = 1e-10;  // tighter than OpenSim's default 1e-5
  const K::ik_frame_report report = K::solve_frame(solver, ws, observed, options);
  const double angle_err = std::max(std::abs(ws.q[shoulder] - a), std::abs(ws.q[elbow] - b));
  std::printf("q = (%.8f, %.8f) rad; RMS marker error %.2e m; %d LM iterations\n", ws.q[shoulder], ws.q[elbow],
              report.rms_error, report.solver.iterations);
  return report.ok() && angle_err < 1e-6 && report.rms_error < 1e-7 ? 0 : 1;
}
