// Inverse dynamics (kinetics/inverse_dynamics.hpp): static cases worked by hand, free fall, the
// second-order Taylor numbers, and properties on random models checked against an independent
// computation (finite-difference accelerations of the library's tested forward kinematics and
// the Jacobian-transpose sum tau = sum_b J_b^T (F_b, N_b)).
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "../kinematics/random_model.hpp"
#include "mbk/kinematics/forward_kinematics.hpp"
#include "mbk/kinetics/inverse_dynamics.hpp"
#include "mbk/kinetics/taylor2.hpp"
#include "support/random.hpp"

using namespace mbk;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using kinetics::external_load;
using kinetics::taylor2;

namespace {
constexpr double g0 = 9.80665;

kinematics::joint pin_joint(std::string name, index_t parent, index_t child, index_t q, const Vector3d& at) {
  kinematics::joint j;
  j.name = std::move(name);
  j.type = kinematics::joint_type::pin;
  j.parent_body = parent;
  j.child_body = child;
  j.parent_offset.p = at;
  j.coordinates = {q};
  j.axes = kinematics::joint_axes(j.type, j.coordinates);
  return j;
}
}  // namespace

TEST_CASE("taylor2 propagates first and second derivatives exactly (closed forms)") {
  // x(t) = 0.7 + 1.3 t + 0.4 t^2 at t = 0: x' = 1.3, x'' = 0.8.
  const taylor2<> x(0.7, 1.3, 0.8);
  const auto check = [](const taylor2<>& f, double v, double d, double dd) {
    CHECK_THAT(f.v, WithinRel(v, 1e-14));
    CHECK_THAT(f.d, WithinRel(d, 1e-14));
    CHECK_THAT(f.dd, WithinRel(dd, 1e-13));
  };
  const double v = 0.7, d = 1.3, dd = 0.8;
  check(sin(x), std::sin(v), std::cos(v) * d, std::cos(v) * dd - std::sin(v) * d * d);
  check(cos(x), std::cos(v), -std::sin(v) * d, -std::sin(v) * dd - std::cos(v) * d * d);
  check(sqrt(x), std::sqrt(v), d / (2 * std::sqrt(v)), dd / (2 * std::sqrt(v)) - d * d / (4 * std::pow(v, 1.5)));
  check(exp(x), std::exp(v), std::exp(v) * d, std::exp(v) * (dd + d * d));
  check(x * x, v * v, 2 * v * d, 2 * d * d + 2 * v * dd);
  check(taylor2<>(1.0) / x, 1 / v, -d / (v * v), 2 * d * d / (v * v * v) - dd / (v * v));
  const double th = 1.0 - std::tanh(v) * std::tanh(v);
  check(tanh(x), std::tanh(v), th * d, th * dd - 2 * std::tanh(v) * th * d * d);
  // atan2(sin x, cos x) = x.
  check(atan2(sin(x), cos(x)), v, d, dd);
  check(atan2(taylor2<>(2.0) * sin(x), taylor2<>(2.0) * cos(x)), v, d, dd);
}

TEST_CASE("Static horizontal arm holding a load: shoulder moment = sum m g d (worked by hand)") {
  // Upper arm 0.30 m (2.0 kg, centre at 0.15 m), forearm + hand (1.5 kg, centre 0.12 m past the
  // elbow), a 10 kg box held 0.25 m past the elbow; both pins about z, the arm along +x, gravity -y.
  kinematics::model_definition d;
  const index_t upper = d.add_body({"upper_arm", 2.0, Vector3d(0.15, 0, 0), Matrix3d::Identity() * 0.02});
  const index_t fore = d.add_body({"forearm", 1.5, Vector3d(0.12, 0, 0), Matrix3d::Identity() * 0.01});
  const index_t qs = d.add_coordinate({"shoulder"}), qe = d.add_coordinate({"elbow"});
  d.add_joint(pin_joint("shoulder", 0, upper, qs, Vector3d(0.1, 1.4, 0)));
  d.add_joint(pin_joint("elbow", upper, fore, qe, Vector3d(0.30, 0, 0)));
  const kinematics::model m(std::move(d));
  kinetics::dynamics_workspace<double> ws(m);
  const VecX<double> zero = VecX<double>::Zero(2);
  const double box = 10.0;
  const external_load<double> load{fore, Vector3d(0, -box * g0, 0), Vector3d(0.1 + 0.30 + 0.25, 1.4, 0), Vector3d::Zero()};
  kinetics::inverse_dynamics(m, ws, zero, zero, zero, std::span(&load, 1));
  const double shoulder = g0 * (2.0 * 0.15 + 1.5 * (0.30 + 0.12) + box * (0.30 + 0.25));
  const double elbow = g0 * (1.5 * 0.12 + box * 0.25);
  CHECK_THAT(ws.tau[qs], WithinRel(shoulder, 1e-13));
  CHECK_THAT(ws.tau[qe], WithinRel(elbow, 1e-13));
  // The shoulder carries the whole weight upwards; the elbow that of the forearm and the box.
  CHECK_THAT(ws.joint_force[0].y(), WithinRel((2.0 + 1.5 + box) * g0, 1e-13));
  CHECK_THAT(ws.joint_force[1].y(), WithinRel((1.5 + box) * g0, 1e-13));
  CHECK_THAT(ws.joint_moment[0].z(), WithinRel(shoulder, 1e-13));
  // Ground supplies everything: the model's total external requirement beyond the box is the
  // shoulder's reaction.
  CHECK_THAT(ws.subtree_force[0].y(), WithinRel((2.0 + 1.5 + box) * g0, 1e-13));

  // Elbow flexed 90 degrees (forearm vertical): its weight and the box now pass over the elbow.
  VecX<double> q(2);
  q << 0.0, std::numbers::pi / 2;
  const external_load<double> up{fore, Vector3d(0, -box * g0, 0), Vector3d(0.1 + 0.30, 1.4 + 0.25, 0), Vector3d::Zero()};
  kinetics::inverse_dynamics(m, ws, q, zero, zero, std::span(&up, 1));
  CHECK_THAT(ws.tau[qe], WithinAbs(0.0, 1e-12));
  CHECK_THAT(ws.tau[qs], WithinRel(g0 * (2.0 * 0.15 + (1.5 + box) * 0.30), 1e-13));
}

TEST_CASE("A spinning body in free fall needs no force and no torque") {
  // Free joint (X-Y-Z body-fixed rotations, then translations); principal inertia, centre at the
  // body origin. Spinning at a constant rate about the body's z axis (the last rotation) keeps
  // omega constant along a principal axis, so I alpha + omega x I omega = 0; the body origin
  // accelerates at g.
  const auto seed = GENERATE(take(20, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  kinematics::model_definition d;
  const Vector3d principal = test::random_vector(rng, 0.05, 0.5);
  const index_t b = d.add_body({"body", test::uniform(rng, 1, 80), Vector3d::Zero(), principal.asDiagonal()});
  kinematics::joint j;
  j.name = "free";
  j.type = kinematics::joint_type::free;
  j.parent_body = 0;
  j.child_body = b;
  for (int k = 0; k < 6; ++k) j.coordinates.push_back(d.add_coordinate({"q" + std::to_string(k)}));
  j.axes = kinematics::joint_axes(j.type, j.coordinates);
  d.add_joint(j);
  const kinematics::model m(std::move(d));
  kinetics::dynamics_workspace<double> ws(m);
  VecX<double> q(6), qd = VecX<double>::Zero(6), qdd = VecX<double>::Zero(6);
  q << test::random_vector(rng, -1.5, 1.5), test::random_vector(rng, -3, 3);
  qd[2] = test::uniform(rng, -20, 20);
  qd.tail<3>() = test::random_vector(rng, -5, 5);
  qdd.tail<3>() = kinetics::standard_gravity();
  kinetics::inverse_dynamics(m, ws, q, qd, qdd);
  const double scale = m.bodies()[1].mass * g0 + principal.maxCoeff() * qd[2] * qd[2];
  for (index_t c = 0; c < 6; ++c) CHECK_THAT(ws.tau[c], WithinAbs(0.0, 1e-12 * scale));
  CHECK(ws.subtree_force[0].norm() < 1e-12 * scale);
  CHECK(ws.joint_force[0].norm() < 1e-12 * scale);
}

namespace {
// Random SPD inertia and mass centres on every body of a random model.
kinematics::model random_dynamic_model(std::mt19937& rng, int bodies) {
  auto info = test::random_model(rng, bodies, 0);
  for (std::size_t b = 1; b < info.def.bodies.size(); ++b) {
    auto& bd = info.def.bodies[b];
    bd.mass_center = test::random_vector(rng, -0.2, 0.2);
    Eigen::Matrix3d A = Eigen::Matrix3d::Random() * 0.2;
    A(0, 0) += test::uniform(rng, -0.1, 0.1);
    bd.inertia = A * A.transpose() + Eigen::Matrix3d::Identity() * test::uniform(rng, 0.01, 0.1);
  }
  return kinematics::model(std::move(info.def));
}

struct body_state {
  Vector3d x, a, omega, alpha;
  Matrix3d R;
};

// Body states by central differences of forward kinematics (double) along
// q(t) = q + qd t + qdd t^2 / 2: independent of taylor2 and of the recursion.
std::vector<body_state> finite_difference_states(const kinematics::model& m, const VecX<double>& q,
                                                 const VecX<double>& qd, const VecX<double>& qdd) {
  const double h = 1e-4;
  std::vector<std::vector<kinematics::rigid_transform<double>>> poses;
  for (const double t : {-h, 0.0, h}) {
    kinematics::kinematics_workspace<double> kw(m);
    const VecX<double> qt = q + qd * t + qdd * (0.5 * t * t);
    kinematics::forward_kinematics(m, kw, qt);
    poses.push_back(kw.body_pose);
  }
  const auto vee = [](const Matrix3d& A) {
    return Vector3d(0.5 * (A(2, 1) - A(1, 2)), 0.5 * (A(0, 2) - A(2, 0)), 0.5 * (A(1, 0) - A(0, 1)));
  };
  std::vector<body_state> out(static_cast<std::size_t>(m.num_bodies()));
  for (std::size_t b = 0; b < out.size(); ++b) {
    const Vector3d c = m.bodies()[b].mass_center;
    const Vector3d xm = poses[0][b] * c, x0 = poses[1][b] * c, xp = poses[2][b] * c;
    const Matrix3d &Rm = poses[0][b].R, &R0 = poses[1][b].R, &Rp = poses[2][b].R;
    const Matrix3d Rd = (Rp - Rm) / (2 * h), Rdd = (Rp - 2 * R0 + Rm) / (h * h);
    out[b] = {x0, (xp - 2 * x0 + xm) / (h * h), vee(Rd * R0.transpose()), vee(Rdd * R0.transpose() + Rd * Rd.transpose()),
              R0};
  }
  return out;
}

// tau = sum_b Jv_b^T F_b + Jw_b^T N_b with the tested station Jacobians of forward_kinematics;
// the angular Jacobian column c comes from the station velocities of two points:
// v_c(x + e) - v_c(x) = w_c x e.
VecX<double> jacobian_transpose_tau(const kinematics::model& m, const VecX<double>& q, const std::vector<body_state>& s,
                                    const Vector3d& gravity, std::span<const external_load<double>> loads) {
  kinematics::kinematics_workspace<double> kw(m);
  kinematics::forward_kinematics(m, kw, q);
  VecX<double> tau = VecX<double>::Zero(m.num_coordinates());
  MatX<double> J0, Jx, Jy;
  const auto add_wrench = [&](index_t b, const Vector3d& at, const Vector3d& F, const Vector3d& N) {
    const auto& pose = kw.body_pose[static_cast<std::size_t>(b)];
    const auto local = [&](const Vector3d& x) { return Vector3d(pose.R.transpose() * (x - pose.p)); };
    kinematics::station_jacobian(m, kw, b, local(at), J0);
    kinematics::station_jacobian(m, kw, b, local(at + Vector3d::UnitX()), Jx);
    kinematics::station_jacobian(m, kw, b, local(at + Vector3d::UnitY()), Jy);
    const MatX<double> dx = Jx - J0, dy = Jy - J0;
    MatX<double> Jw(3, m.num_coordinates());
    Jw.row(0) = dy.row(2);   // w x e_y = (-w_z, 0, w_x)
    Jw.row(1) = -dx.row(2);  // w x e_x = (0, w_z, -w_y)
    Jw.row(2) = dx.row(1);
    tau += J0.transpose() * F + Jw.transpose() * N;
  };
  for (index_t b = 1; b < m.num_bodies(); ++b) {
    const auto& bd = m.bodies()[static_cast<std::size_t>(b)];
    const auto& st = s[static_cast<std::size_t>(b)];
    const Matrix3d I = st.R * bd.inertia * st.R.transpose();
    add_wrench(b, st.x, bd.mass * (st.a - gravity), I * st.alpha + st.omega.cross(I * st.omega));
  }
  for (const auto& l : loads) add_wrench(l.body, l.point, -l.force, -l.torque);
  return tau;
}
}  // namespace

TEST_CASE("Inverse dynamics equals sum_b J_b^T (F_b, N_b) with finite-difference accelerations (random models)") {
  const auto seed = GENERATE(take(30, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const auto m = random_dynamic_model(rng, std::uniform_int_distribution<int>(1, 8)(rng));
  const index_t nq = m.num_coordinates();
  VecX<double> q(nq), qd(nq), qdd(nq);
  for (index_t i = 0; i < nq; ++i) {
    q[i] = test::uniform(rng, -1, 1);
    qd[i] = test::uniform(rng, -2, 2);
    qdd[i] = test::uniform(rng, -5, 5);
  }
  std::vector<external_load<double>> loads;
  for (int k = 0; k < 2; ++k)
    loads.push_back({std::uniform_int_distribution<index_t>(1, m.num_bodies() - 1)(rng), test::random_vector(rng, -100, 100),
                     test::random_vector(rng, -1, 1), test::random_vector(rng, -10, 10)});
  const Vector3d gravity = test::random_vector(rng, -10, 10);
  kinetics::dynamics_workspace<double> ws(m);
  kinetics::inverse_dynamics(m, ws, q, qd, qdd, std::span<const external_load<double>>(loads), gravity);

  const auto s = finite_difference_states(m, q, qd, qdd);
  for (index_t b = 1; b < m.num_bodies(); ++b) {
    const auto i = static_cast<std::size_t>(b);
    CAPTURE(b);
    CHECK((ws.com[i] - s[i].x).norm() < 1e-12);
    CHECK((ws.com_acceleration[i] - s[i].a).norm() < 1e-5 * (1 + s[i].a.norm()));
    CHECK((ws.omega[i] - s[i].omega).norm() < 1e-6 * (1 + s[i].omega.norm()));
    CHECK((ws.alpha[i] - s[i].alpha).norm() < 1e-5 * (1 + s[i].alpha.norm()));
  }
  const VecX<double> expected = jacobian_transpose_tau(m, q, s, gravity, loads);
  const double scale = 1 + (nq > 0 ? expected.cwiseAbs().maxCoeff() : 0.0);
  for (index_t c = 0; c < nq; ++c) {
    CAPTURE(c);
    CHECK_THAT(ws.tau[c], WithinAbs(expected[c], 1e-5 * scale));
  }
  // Whole-body balance: the external wrench the motion still needs is sum_b m_b (a_b - g) minus
  // the applied forces.
  Vector3d total = Vector3d::Zero();
  for (index_t b = 1; b < m.num_bodies(); ++b)
    total += m.bodies()[static_cast<std::size_t>(b)].mass * (s[static_cast<std::size_t>(b)].a - gravity);
  for (const auto& l : loads) total -= l.force;
  CHECK((ws.subtree_force[0] - total).norm() < 1e-5 * (1 + total.norm()));
}

TEST_CASE("Bottom-up and top-down joint wrenches agree when the external load is exact (random models)") {
  // Apply the whole-body requirement as one external load on a random body: the model is then
  // in balance (no residual), and every joint's wrench from its distal subtree (the recursion,
  // bottom-up) equals minus that of everything proximal (top-down, summed here body by body).
  const auto seed = GENERATE(take(30, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  const auto m = random_dynamic_model(rng, std::uniform_int_distribution<int>(2, 8)(rng));
  const index_t nq = m.num_coordinates(), nb = m.num_bodies();
  VecX<double> q(nq), qd(nq), qdd(nq);
  for (index_t i = 0; i < nq; ++i) {
    q[i] = test::uniform(rng, -1, 1);
    qd[i] = test::uniform(rng, -2, 2);
    qdd[i] = test::uniform(rng, -5, 5);
  }
  kinetics::dynamics_workspace<double> ws(m);
  kinetics::inverse_dynamics(m, ws, q, qd, qdd);
  const index_t target = std::uniform_int_distribution<index_t>(1, nb - 1)(rng);
  const Vector3d point = test::random_vector(rng, -1, 1);
  const Vector3d F = ws.subtree_force[0], M0 = ws.subtree_moment[0];
  const external_load<double> load{target, F, point, M0 - point.cross(F)};
  // Per-body wrenches (about ground's origin) before the load, for the top-down sums.
  std::vector<Vector3d> bf(static_cast<std::size_t>(nb)), bm(static_cast<std::size_t>(nb));
  for (index_t b = 0; b < nb; ++b) {
    const auto i = static_cast<std::size_t>(b);
    const auto& bd = m.bodies()[i];
    const Matrix3d R = [&] {
      Matrix3d out;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) out(r, c) = ws.kinematics.body_pose[i].R(r, c).v;
      return out;
    }();
    const Matrix3d I = R * bd.inertia * R.transpose();
    bf[i] = bd.mass * (ws.com_acceleration[i] - kinetics::standard_gravity());
    bm[i] = ws.com[i].cross(bf[i]) + I * ws.alpha[i] + ws.omega[i].cross(I * ws.omega[i]);
  }
  bf[static_cast<std::size_t>(target)] -= load.force;
  bm[static_cast<std::size_t>(target)] -= point.cross(load.force) + load.torque;
  kinetics::inverse_dynamics(m, ws, q, qd, qdd, std::span(&load, 1));
  const double scale = 1 + F.norm() + M0.norm();
  CHECK(ws.subtree_force[0].norm() < 1e-9 * scale);
  CHECK(ws.subtree_moment[0].norm() < 1e-9 * scale);
  for (index_t j = 0; j < m.num_joints(); ++j) {
    CAPTURE(j);
    // Bodies distal to joint j: those whose path to ground crosses it.
    const index_t child = m.tree(j).child;
    Vector3d top_f = Vector3d::Zero(), top_m = Vector3d::Zero();
    for (index_t b = 1; b < nb; ++b) {
      bool distal = false;
      for (index_t x = b; x != 0; x = m.tree(m.parent_joint(x)).parent) distal = distal || x == child;
      if (distal) continue;
      top_f += bf[static_cast<std::size_t>(b)];
      top_m += bm[static_cast<std::size_t>(b)];
    }
    const auto& op = ws.kinematics.joint_point[static_cast<std::size_t>(j)];
    const Vector3d o(op[0].v, op[1].v, op[2].v);
    CHECK((ws.joint_force[static_cast<std::size_t>(j)] + top_f).norm() < 1e-9 * scale);
    CHECK((ws.joint_moment[static_cast<std::size_t>(j)] + (top_m - o.cross(top_f))).norm() < 1e-9 * scale);
  }
}

TEST_CASE("Inverse dynamics rejects mismatched sizes and loads on unknown bodies") {
  std::mt19937 rng(7);
  const auto m = random_dynamic_model(rng, 3);
  kinetics::dynamics_workspace<double> ws(m);
  const VecX<double> z = VecX<double>::Zero(m.num_coordinates()), bad = VecX<double>::Zero(m.num_coordinates() + 1);
  CHECK_THROWS_AS(kinetics::inverse_dynamics(m, ws, bad, z, z), mbk::invalid_argument);
  const external_load<double> load{m.num_bodies(), Vector3d::Zero(), Vector3d::Zero(), Vector3d::Zero()};
  CHECK_THROWS_AS(kinetics::inverse_dynamics(m, ws, z, z, z, std::span(&load, 1)), mbk::invalid_argument);
  kinetics::dynamics_workspace<double> other(random_dynamic_model(rng, 5));
  CHECK_THROWS_AS(kinetics::inverse_dynamics(m, other, z, z, z), mbk::invalid_argument);
}
