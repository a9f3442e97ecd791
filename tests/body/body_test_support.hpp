#pragma once
// Helpers shared by the body-model tests: random parameters and central finite differences.
#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "mbk/body/body_model.hpp"
#include "mbk/body/fit.hpp"
#include "mbk/body/forward.hpp"
#include "mbk/body/procedural_body.hpp"
#include "mbk/core/skeleton.hpp"

namespace mbk::test {

/// Random parameters: beta in [-2, 2], joint rotations of up to `max_angle` rad, translation in
/// [-1, 1] m.
template <class T, class Real>
body::body_parameters<T> random_parameters(const body::body_model<Real>& m, std::mt19937& rng, double max_angle = 1.5) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  body::body_parameters<T> p(m);
  for (index_t i = 0; i < p.beta.size(); ++i) p.beta[i] = T(2.0 * u(rng));
  for (index_t k = 0; k < m.joints(); ++k) {
    Eigen::Vector3d axis(u(rng), u(rng), u(rng));
    axis = axis.normalized() * (max_angle * 0.5 * (u(rng) + 1.0));
    for (int c = 0; c < 3; ++c) p.theta[3 * k + c] = T(axis[c]);
  }
  p.translation = Vec3<T>(T(u(rng)), T(u(rng)), T(u(rng)));
  return p;
}

/// Writes parameter i of the layout [beta | theta | t] (the Jacobians' column order).
template <class T>
T& parameter(body::body_parameters<T>& p, index_t i) {
  const index_t S = p.beta.size(), P = p.theta.size();
  if (i < S) return p.beta[i];
  if (i < S + P) return p.theta[i - S];
  return p.translation[i - S - P];
}

inline const body::body_model<double>& procedural() {
  static const body::body_model<double> m = body::make_procedural_body<double>();
  return m;
}
inline std::vector<std::string> body_25b_names() {
  std::vector<std::string> n;
  for (const auto& k : skeleton_data::body_25b) n.emplace_back(k.name);
  return n;
}
/// A pose on the degrees of freedom BODY_25B keypoints observe on the procedural body: any root
/// orientation; hip, shoulder, knee, elbow, ankle and spine rotations of up to `amplitude` rad
/// about axes the keypoints see (no axial twist of the forearm or hand, which no keypoint fixes).
inline VecX<double> observable_pose(const body::body_model<double>& m, std::mt19937& rng, double amplitude) {
  std::uniform_real_distribution<double> u(-1, 1);
  VecX<double> theta = VecX<double>::Zero(3 * m.joints());
  Vec3<double> root(u(rng), u(rng), u(rng));
  theta.head<3>() = root.normalized() * 3.0 * std::abs(u(rng));
  for (const char* j : {"hip_r", "hip_l", "shoulder_r", "shoulder_l", "lumbar"})
    for (int c = 0; c < 3; ++c) theta[3 * m.joint_index(j) + c] = amplitude * u(rng);
  for (const char* j : {"knee_r", "knee_l", "ankle_r", "ankle_l"}) theta[3 * m.joint_index(j) + 1] = amplitude * std::abs(u(rng));
  for (const char* j : {"elbow_r", "elbow_l"}) theta[3 * m.joint_index(j) + 1] = -amplitude * std::abs(u(rng)) - 0.3;
  for (const char* j : {"head"}) theta[3 * m.joint_index(j) + 1] = 0.5 * amplitude * u(rng);
  return theta;
}
/// Keypoints (frames x 3N) of the bound model points at the given parameters.
inline MatXRowMajor<double> keypoints_of(const body::body_model<double>& m, const std::vector<body::keypoint_binding>& bindings, index_t N,
                                  const VecX<double>& beta, const MatXRowMajor<double>& thetas, const RowsX3<double>& t) {
  MatXRowMajor<double> y = MatXRowMajor<double>::Constant(thetas.rows(), 3 * N, std::numeric_limits<double>::quiet_NaN());
  body::body_workspace<double> ws(m);
  RowsX3<double> v(m.vertices(), 3);
  for (index_t f = 0; f < thetas.rows(); ++f) {
    body::body_parameters<double> p(m);
    p.beta = beta;
    p.theta = thetas.row(f).transpose();
    p.translation = t.row(f).transpose();
    forward(m, p, ws, v);
    for (const auto& b : bindings)
      y.row(f).segment<3>(3 * b.keypoint) = b.is_joint ? ws.posed_joints.row(b.index) : v.row(b.index);
  }
  return y;
}
inline std::string describe(const body::fit_result& r) {
  std::string s = "shape stage: status " + std::to_string(static_cast<int>(r.shape_summary.status)) + ", " +
                  std::to_string(r.shape_summary.iterations) + " iterations, cost " +
                  std::to_string(r.shape_summary.final_cost) + "; frames:";
  for (const auto st : r.frame_status) s += " " + std::to_string(static_cast<int>(st));
  return s;
}

/// Three simulations of a data term (body/fit.hpp's bootstrap) over `frames`: noise-free
/// (sigma 0), and the antithetic pair +sigma / -sigma drawn from one generator state.
template <class Term>
struct simulated_triple {
  Term exact, plus, minus;
};
template <class Term>
simulated_triple<Term> simulate_three(const Term& term, const std::vector<body::keypoint_binding>& bindings,
                                      const std::vector<index_t>& frames, const std::vector<RowsX3<double>>& points,
                                      double sigma, std::uint64_t seed) {
  std::mt19937_64 g(seed);
  Term exact = term.simulated(bindings, frames, points, 0.0, g);
  const std::mt19937_64 state = g;
  auto g1 = state, g2 = state;
  Term plus = term.simulated(bindings, frames, points, sigma, g1);
  Term minus = term.simulated(bindings, frames, points, -sigma, g2);
  return {std::move(exact), std::move(plus), std::move(minus)};
}

/// Calls visit(frame, binding, model point, observed) for every binding in each of `frames`
/// (points[i]: bindings x 3 for frames[i]), observed as `term` says.
template <class Term, class Visit>
void for_each_binding(const Term& term, const std::vector<body::keypoint_binding>& bindings,
                      const std::vector<index_t>& frames, const std::vector<RowsX3<double>>& points, Visit visit) {
  for (std::size_t i = 0; i < frames.size(); ++i)
    for (std::size_t j = 0; j < bindings.size(); ++j)
      visit(frames[i], bindings[j], Vec3<double>(points[i].row(static_cast<index_t>(j)).transpose()),
            term.observed(frames[i], bindings[j]));
}

}  // namespace mbk::test
