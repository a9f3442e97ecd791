#pragma once
// mbk's built-in body: a licence-free, file-free parametric human figure whose skeleton is the
// one of body/procedural_proportions.hpp (the IK component's built-in model uses the same
// tables). What it is: an anthropometric approximation, a smooth closed 2-manifold triangle
// mesh (genus 0) shaped by published population means (stature fractions, ANSUR II girths) and
// three interpretable parameters; what it is not: a statistical shape space learned from scans
// (no pose-dependent deformation, no faces or fingers, no individual body shape beyond the three
// parameters).
//
// Construction. A coarse quad "cage" (trunk tube of 12-vertex rings; legs, arms and neck/head
// as 8-vertex tubes branching from 2 x 2 patches of the trunk, so that the cage is closed and
// genus 0 by construction) is placed from the proportion tables, then refined by Catmull-Clark
// subdivision (mesh/catmull_clark.hpp). Subdivision is linear with convex weights, so it
// carries the blend shapes and the skinning weights assigned to the cage, which stay a
// partition of unity and become smooth. The mesh is posed with the arms abducted by
// proportions::rest_arm_abduction_deg.
//
// Shape parameters. With stature H (m), girth g (0 = the population mean; a girth grows by the
// factor 1 + adiposity x g) and sex s in [-1 (female mean), +1 (male mean)], every vertex is
//   v(H, g, s) = H [u0 + g ug + s us + g s ugs]
// (bilinear interpolation of the four bodies female/male x g = 0/1, scaled by H), which is linear
// in beta = (H - H_ref, H g, H s, H g s) with template H_ref u0 and directions (u0, ug, us, ugs).
// procedural_beta() / procedural_shape_of() convert. Joints scale the same way (they do not
// depend on g). Vertical coordinates depend on H only (the feet and head take no girth), and the
// mesh is stretched so that its lowest point is at z = 0 and its highest at z = H exactly.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/SparseCore>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "mbk/body/body_model.hpp"
#include "mbk/body/procedural_proportions.hpp"
#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/mesh/catmull_clark.hpp"
#include "mbk/mesh/polygon_mesh.hpp"

namespace mbk::body {

/// The interpretable parameters of the procedural body.
struct procedural_shape {
  double stature = 1.70;  ///< m
  double girth = 0.0;     ///< relative girth change (0: population mean; about -0.3 lean to +0.6 obese)
  double sex = 0.0;       ///< -1 female mean proportions, +1 male, 0 their average
};

/// Stature of the template (beta = 0).
inline constexpr double procedural_reference_stature = 1.70;

/// beta = (H - H_ref, H g, H s, H g s).
[[nodiscard]] inline VecX<double> procedural_beta(const procedural_shape& p) {
  MBK_EXPECTS(std::isfinite(p.stature) && p.stature > 0, "stature", p.stature, "expected a positive stature in metres");
  MBK_EXPECTS(std::isfinite(p.girth) && p.girth > -1, "girth", p.girth, "expected a finite girth > -1");
  MBK_EXPECTS(std::isfinite(p.sex), "sex", p.sex, "expected a finite value (-1 female, +1 male)");
  VecX<double> b(4);
  b << p.stature - procedural_reference_stature, p.stature * p.girth, p.stature * p.sex, p.stature * p.girth * p.sex;
  return b;
}

/// The parameters of a beta (its last component is implied by the first three; a fitted beta
/// that disagrees with it is a shape outside the procedural family, reported by `mismatch`).
struct procedural_shape_estimate {
  procedural_shape shape;
  double mismatch = 0.0;  ///< |beta_3 - H g s| / H
};
[[nodiscard]] inline procedural_shape_estimate procedural_shape_of(const VecX<double>& beta) {
  MBK_EXPECTS(beta.size() == 4, "beta size", beta.size(), "expected the procedural body's 4 parameters");
  procedural_shape_estimate e;
  const double H = procedural_reference_stature + beta[0];
  e.shape.stature = H;
  e.shape.girth = beta[1] / H;
  e.shape.sex = beta[2] / H;
  e.mismatch = std::abs(beta[3] - H * e.shape.girth * e.shape.sex) / H;
  return e;
}

struct procedural_options {
  int subdivision_levels = 2;  ///< 0: the cage itself; 2: about 8,600 vertices
  /// Move the skin over the surface landmarks that the smooth surface does not reach (the nose
  /// tip, the back of the heels: detail::procedural::cover_landmarks), so that every landmark
  /// lies a few millimetres under the skin. Off by default: the default body keeps its measured
  /// shape; a synthetic subject (synth/subject_body.hpp), whose keypoints are the landmarks, turns
  /// it on so that its silhouettes contain its keypoints.
  bool cover_landmarks = false;
};

namespace detail::procedural {

namespace P = proportions;
using vec3 = Eigen::Vector3d;
constexpr double pi = std::numbers::pi;

struct influence {
  int joint;
  double weight;
};

/// The cage for one corner body (sex = -1 or +1, girth g), at stature 1. Topology and weights
/// do not depend on the corner.
struct cage {
  std::vector<vec3> points;
  std::vector<std::vector<influence>> weights;
  std::vector<std::array<std::int32_t, 4>> quads;

  int add(const vec3& p, std::vector<influence> w) {
    points.push_back(p);
    weights.push_back(std::move(w));
    return static_cast<int>(points.size()) - 1;
  }
  void quad(int a, int b, int c, int d) { quads.push_back({a, b, c, d}); }
  /// Quads joining two rings of equal size, vertex i to vertex i.
  template <std::size_t N>
  void tube(const std::array<int, N>& a, const std::array<int, N>& b) {
    for (std::size_t i = 0; i < N; ++i) quad(a[i], a[(i + 1) % N], b[(i + 1) % N], b[i]);
  }
  /// Closes an 8-ring whose corners are its even entries with four quads around `centre`.
  void cap(const std::array<int, 8>& r, int centre) {
    for (int j = 0; j < 4; ++j) quad(r[static_cast<std::size_t>((2 * j + 7) % 8)], r[static_cast<std::size_t>(2 * j)],
                                     r[static_cast<std::size_t>(2 * j + 1)], centre);
  }
};

/// Ramanujan's perimeter of an ellipse with semi-axes a, b.
[[nodiscard]] inline double ellipse_perimeter(double a, double b) {
  return pi * (3 * (a + b) - std::sqrt((3 * a + b) * (a + 3 * b)));
}
/// Semi-axes (lateral, anteroposterior) of the ellipse with the given circumference and
/// breadth-to-depth ratio.
[[nodiscard]] inline std::pair<double, double> ellipse_axes(double circumference, double ratio) {
  const double depth = circumference / ellipse_perimeter(ratio, 1.0);
  return {ratio * depth, depth};
}

// Catmull-Clark pulls a convex ring of n control points inwards: a regular n-gon of radius 1
// has the limit radius (4 + 2 cos(2 pi / n)) / 6 at its vertices, 0.902 for n = 8 and 0.955 for
// n = 12. The cage's radial offsets are enlarged by the inverse so that girths come out close to
// the tables.
inline const double inflate8 = 6.0 / (4.0 + 2.0 * std::cos(2 * pi / 8));
inline const double inflate12 = 6.0 / (4.0 + 2.0 * std::cos(2 * pi / 12));

inline constexpr std::array<double, 8> limb_angles_deg{45, 0, -45, -90, -135, 180, 135, 90};  // legs, neck
inline constexpr std::array<double, 8> arm_angles_deg{-45, -90, -135, 180, 135, 90, 45, 0};

struct body_frame {
  double sex, girth;
  [[nodiscard]] double girth_factor(double adiposity) const { return 1.0 + adiposity * girth; }
  [[nodiscard]] vec3 joint(P::joint j) const {
    const auto p = P::joint_position(P::index(j), sex);
    return {p[0], p[1], p[2]};
  }
};

/// Rotation of the arm chain into the rest A pose: about the x axis through the shoulder centre,
/// raising the arm laterally (side = +1 left, -1 right).
[[nodiscard]] inline vec3 abduct(const vec3& p, const vec3& shoulder, double side) {
  const double a = side * P::rest_arm_abduction_deg * pi / 180.0;
  const vec3 d = p - shoulder;
  return shoulder + vec3(d.x(), d.y() * std::cos(a) - d.z() * std::sin(a), d.y() * std::sin(a) + d.z() * std::cos(a));
}

[[nodiscard]] inline const P::trunk_section_def& trunk(std::string_view name) {
  for (const auto& t : P::trunk_sections)
    if (t.name == name) return t;
  throw invalid_argument("procedural body: no trunk section " + std::string(name));
}
[[nodiscard]] inline const P::limb_section_def& limb(std::string_view name) {
  for (const auto& l : P::limb_sections)
    if (l.name == name) return l;
  throw invalid_argument("procedural body: no limb section " + std::string(name));
}

/// Builds the cage of one corner body.
[[nodiscard]] inline cage build_cage(double sex, double girth) {
  using J = P::joint;
  const body_frame B{sex, girth};
  cage c;
  auto w1 = [](J j) { return std::vector<influence>{{P::index(j), 1.0}}; };
  auto w2 = [](J a, double wa, J b) { return std::vector<influence>{{P::index(a), wa}, {P::index(b), 1.0 - wa}}; };

  // ---- Trunk: 12-vertex rings, vertex i at azimuth 30 i degrees from anterior towards the left.
  // A section is an ellipse of the table's circumference and breadth-to-depth ratio; girth grows
  // its anteroposterior axis faster than its lateral one (fat gathers in front and behind, and
  // the arm holes stay where the arms are), by factors whose mean is the table's adiposity.
  struct trunk_level {
    double z, lateral, depth, x_centre;
  };
  auto level = [&](std::string_view name, double lateral_share = 0.7) {
    const auto& t = trunk(name);
    const auto [a, b] = ellipse_axes(t.circumference.at(sex), t.breadth_to_depth.at(sex));
    return trunk_level{t.z.at(sex), a * (1 + lateral_share * t.adiposity * girth),
                       b * (1 + (2 - lateral_share) * t.adiposity * girth), t.x_centre};
  };
  auto blend = [](const trunk_level& a, const trunk_level& b, double t) {
    return trunk_level{a.z + t * (b.z - a.z), a.lateral + t * (b.lateral - a.lateral), a.depth + t * (b.depth - a.depth),
                       a.x_centre + t * (b.x_centre - a.x_centre)};
  };
  auto ring_point = [&](const trunk_level& L, int i) {
    const double phi = i * pi / 6.0;
    return vec3(L.x_centre + inflate12 * L.depth * std::cos(phi), inflate12 * L.lateral * std::sin(phi), L.z);
  };
  const trunk_level buttock = level("buttock"), waist = level("waist"), lower_chest = level("lower_chest"),
                    chest = level("chest"), axilla = level("axilla", 0.4);
  const trunk_level pelvis_level = blend(buttock, waist, 0.45);
  // Upper chest, between the axilla and the shoulders: the axilla section, slightly smaller.
  trunk_level upper_chest = axilla;
  upper_chest.z = 0.795;
  upper_chest.lateral *= 0.97;
  upper_chest.depth *= 0.97;
  // Anteroposterior growth of the upper trunk, which moves the front and back of the arm holes.
  const double ap_growth = axilla.depth / ellipse_axes(trunk("axilla").circumference.at(sex),
                                                       trunk("axilla").breadth_to_depth.at(sex)).second;

  using ring12 = std::array<int, 12>;
  auto full_ring = [&](const trunk_level& L, const std::vector<influence>& w) {
    ring12 r{};
    for (int i = 0; i < 12; ++i) r[static_cast<std::size_t>(i)] = c.add(ring_point(L, i), w);
    return r;
  };
  // T0 buttock (legs start here), T1 pelvis, T2 waist, T3 lower chest, T4 chest.
  const ring12 T0 = full_ring(buttock, w1(J::pelvis));
  const ring12 T1 = full_ring(pelvis_level, w1(J::pelvis));
  const ring12 T2 = full_ring(waist, w2(J::lumbar, 0.7, J::pelvis));
  const ring12 T3 = full_ring(lower_chest, w2(J::thorax, 0.5, J::lumbar));
  const ring12 T4 = full_ring(chest, w1(J::thorax));
  // Lateral vertices of T0 blend into the thighs.
  for (int i : {2, 3, 4}) c.weights[static_cast<std::size_t>(T0[static_cast<std::size_t>(i)])] = w2(J::pelvis, 0.6, J::hip_l);
  for (int i : {8, 9, 10}) c.weights[static_cast<std::size_t>(T0[static_cast<std::size_t>(i)])] = w2(J::pelvis, 0.6, J::hip_r);

  // T5 axilla, T6 upper chest, T7 shoulder top. Columns 2..4 (left) and 8..10 (right) of rows
  // T5..T7 form the arm holes; T6[3] and T6[9] are the arm patches' centres (the fingertip
  // caps), and T7's columns 0, 1, 5, 6, 7, 11 are the neck base.
  ring12 T5{}, T6{}, T7{};
  const vec3 sh_l = B.joint(J::shoulder_l), sh_r = B.joint(J::shoulder_r);
  const double acromion_y = 0.5 * (sex < 0 ? 0.225 : 0.236);  // ANSUR II biacromial breadth / 2
  for (int i = 0; i < 12; ++i) {
    const bool arm = (i >= 2 && i <= 4) || (i >= 8 && i <= 10);
    const auto w = arm ? w2(J::thorax, 0.5, i < 6 ? J::shoulder_l : J::shoulder_r) : w1(J::thorax);
    T5[static_cast<std::size_t>(i)] = c.add(ring_point(axilla, i), w);
  }
  // Arm-hole geometry (left side; the right mirrors y): front/back folds and shoulder top.
  auto armhole = [&](double side, const vec3& sh, int col_front, int col_mid, int col_back) {
    const auto sd = static_cast<std::size_t>(col_front), sm = static_cast<std::size_t>(col_mid),
               sb = static_cast<std::size_t>(col_back);
    const J shoulder = side > 0 ? J::shoulder_l : J::shoulder_r;
    const double g = ap_growth;
    // Axilla row: the chest ring, pulled in under the arm; the hollow of the axilla keeps its
    // lateral position whatever the girth.
    {
      auto& p = c.points[static_cast<std::size_t>(T5[sm])];
      const auto [a0, b0] = ellipse_axes(trunk("axilla").circumference.at(sex), trunk("axilla").breadth_to_depth.at(sex));
      (void)b0;
      p.y() = side * 0.94 * inflate12 * a0;
    }
    // Middle row: front and back of the shoulder around the joint (T6[mid] is the arm's cap).
    T6[sd] = c.add(vec3(sh.x() + 0.058 * g, sh.y() + side * 0.004 * g, 0.800), w2(J::thorax, 0.4, shoulder));
    T6[sb] = c.add(vec3(sh.x() - 0.066 * g, sh.y() + side * 0.002 * g, 0.800), w2(J::thorax, 0.4, shoulder));
    // Top row: front-top, acromion, back-top.
    T7[sd] = c.add(vec3(sh.x() + 0.036 * g, side * (acromion_y - 0.012), 0.836), w2(J::thorax, 0.5, shoulder));
    T7[sm] = c.add(vec3(sh.x() - 0.006, side * (acromion_y + 0.004 * (g - 1)), 0.846), w2(J::thorax, 0.3, shoulder));
    T7[sb] = c.add(vec3(sh.x() - 0.052 * g, side * (acromion_y - 0.014), 0.836), w2(J::thorax, 0.5, shoulder));
  };
  armhole(+1, sh_l, 2, 3, 4);
  armhole(-1, sh_r, 10, 9, 8);
  for (int i : {0, 1, 5, 6, 7, 11}) T6[static_cast<std::size_t>(i)] = c.add(ring_point(upper_chest, i), w1(J::thorax));
  // Neck base (T7 columns 0, 1, 5, 6, 7, 11) and the top cap's neck-side vertices I1, I3.
  const auto& neck_t = trunk("neck");
  const double neck_g = B.girth_factor(neck_t.adiposity);
  const auto [neck_a, neck_b] = ellipse_axes(neck_t.circumference.at(sex) * neck_g * 1.30, 1.15);
  const double neck_x = -0.012;
  auto neck_base = [&](double phi_deg, double z) {
    const double phi = phi_deg * pi / 180.0;
    return vec3(neck_x + inflate8 * neck_b * std::cos(phi), inflate8 * neck_a * std::sin(phi), z);
  };
  const auto wn = w2(J::thorax, 0.5, J::neck);
  T7[0] = c.add(neck_base(0, 0.822), wn);
  T7[1] = c.add(neck_base(45, 0.830), wn);
  T7[11] = c.add(neck_base(-45, 0.830), wn);
  T7[5] = c.add(neck_base(135, 0.848), wn);
  T7[7] = c.add(neck_base(-135, 0.848), wn);
  T7[6] = c.add(neck_base(180, 0.852), wn);
  const int I1 = c.add(neck_base(90, 0.842), wn), I3 = c.add(neck_base(-90, 0.842), wn);

  // Trunk quads between consecutive rings (the arm patches excluded).
  const std::array<ring12, 8> T{T0, T1, T2, T3, T4, T5, T6, T7};
  for (std::size_t k = 0; k + 1 < T.size(); ++k)
    for (int i = 0; i < 12; ++i) {
      const bool patch = k >= 5 && ((i >= 2 && i < 4) || (i >= 8 && i < 10));
      if (patch) continue;
      const auto a = static_cast<std::size_t>(i), b = static_cast<std::size_t>((i + 1) % 12);
      c.quad(T[k][a], T[k][b], T[k + 1][b], T[k + 1][a]);
    }
  // Shoulder tops: between the arm-hole top row and the neck base.
  c.quad(T7[2], T7[1], I1, T7[3]);
  c.quad(T7[3], I1, T7[5], T7[4]);
  c.quad(T7[11], T7[10], T7[9], I3);
  c.quad(I3, T7[9], T7[8], T7[7]);

  // ---- Legs: 8-vertex rings in the order of limb_angles_deg (world azimuths), starting from
  // the bottom-cap patches of T0 around the crotch vertex.
  const int crotch = c.add(vec3(0.0, 0.0, 0.470), std::vector<influence>{{P::index(J::pelvis), 0.7},
                                                                         {P::index(J::hip_l), 0.15},
                                                                         {P::index(J::hip_r), 0.15}});
  using ring8 = std::array<int, 8>;
  const ring8 leg_root_l{T0[2], T0[1], T0[0], crotch, T0[6], T0[5], T0[4], T0[3]};
  const ring8 leg_root_r{T0[0], T0[11], T0[10], T0[9], T0[8], T0[7], T0[6], crotch};
  auto leg = [&](double side, const ring8& root, J hip, J knee, J ankle, J mtp) {
    const vec3 K = B.joint(knee), A = B.joint(ankle);
    const auto& thigh = limb("thigh");
    const auto& knee_s = limb("knee");
    const auto& calf = limb("calf");
    const auto& ankle_s = limb("ankle");
    // Radial profile per azimuth: fat grows more laterally than medially (the thighs meet).
    auto radius = [&](double r0, double adiposity, double phi_deg, double medial_factor) {
      const double lateral = std::sin(phi_deg * pi / 180.0) * side;  // +1 lateral, -1 medial
      const double shape = lateral < 0 ? 1.0 + lateral * (1.0 - medial_factor) : 1.0;
      const double fat = 1.0 + adiposity * girth * (1.0 + 0.5 * lateral);
      return inflate8 * r0 * shape * fat;
    };
    auto ring_at = [&](const vec3& centre, double r0, double adiposity, double medial_factor,
                       const std::vector<influence>& w) {
      ring8 r{};
      for (std::size_t i = 0; i < 8; ++i) {
        const double phi = limb_angles_deg[i];
        const double rad = radius(r0, adiposity, phi, medial_factor);
        r[i] = c.add(centre + rad * vec3(std::cos(phi * pi / 180.0), std::sin(phi * pi / 180.0), 0.0), w);
      }
      return r;
    };
    const double r_thigh = thigh.circumference.at(sex) / (2 * pi);
    // The thigh's centre sits lateral of the hip joint so that the medial surfaces just meet.
    const double thigh_y = side * (0.010 + 0.85 * inflate8 * r_thigh);
    auto at_z = [&](const vec3& a, const vec3& b, double z) { return a + (b - a) * ((a.z() - z) / (a.z() - b.z())); };
    const vec3 upper = vec3(-0.004, thigh_y, 0.449);
    const ring8 L1 = ring_at(upper, r_thigh, thigh.adiposity, 0.85, w1(hip));
    const double rk = knee_s.circumference.at(sex) / (2 * pi);
    auto lerp_r = [&](double t) { return r_thigh + t * (rk - r_thigh); };
    const vec3 mid = at_z(upper, K, 0.385);
    const ring8 L2 = ring_at(mid, lerp_r(0.40), 0.5 * (thigh.adiposity + knee_s.adiposity), 0.92, w1(hip));
    const vec3 low = at_z(upper, K, 0.330);
    const ring8 L3 = ring_at(low, lerp_r(0.80), knee_s.adiposity, 1.0, w2(hip, 0.75, knee));
    const ring8 L4 = ring_at(K + vec3(0.004, 0, 0), rk, knee_s.adiposity, 1.0, w2(hip, 0.5, knee));
    const double rc = calf.circumference.at(sex) / (2 * pi), ra = ankle_s.circumference.at(sex) / (2 * pi);
    const vec3 below = at_z(K, A, 0.250) + vec3(-0.003, 0, 0);
    const ring8 L5 = ring_at(below, 0.5 * (rk + rc) * 0.98, 0.5 * (knee_s.adiposity + calf.adiposity), 1.0,
                             w2(knee, 0.8, hip));
    const vec3 calf_c = at_z(K, A, 0.200) + vec3(-0.010, 0, 0);
    const ring8 L6 = ring_at(calf_c, rc, calf.adiposity, 1.0, w1(knee));
    const vec3 lower = at_z(K, A, 0.130) + vec3(-0.006, 0, 0);
    const ring8 L7 = ring_at(lower, 0.5 * (rc + ra), 0.5 * (calf.adiposity + ankle_s.adiposity), 1.0, w1(knee));
    const vec3 ank = at_z(K, A, 0.061);
    const ring8 L8 = ring_at(ank, ra, ankle_s.adiposity, 1.0, w2(knee, 0.6, ankle));
    // Foot (no girth parameter, sex-independent shape): a bend from the ankle to the toes. In the
    // foot rings azimuth 0 (front of the leg) becomes the dorsum and 180 (back) the sole.
    const double y0 = A.y();
    auto foot_ring = [&](double x, double z_bottom, double z_top, double half_breadth, const std::vector<influence>& w) {
      ring8 r{};
      const double zc = 0.5 * (z_bottom + z_top), hz = 0.5 * (z_top - z_bottom);
      for (std::size_t i = 0; i < 8; ++i) {
        const double phi = limb_angles_deg[i] * pi / 180.0;
        r[i] = c.add(vec3(x, y0 + inflate8 * half_breadth * std::sin(phi), zc + inflate8 * hz * std::cos(phi)), w);
      }
      return r;
    };
    // Heel ring: tilted 45 degrees, from the instep (front) to the back of the heel.
    ring8 L9{};
    {
      const vec3 centre(-0.004, y0, 0.032);
      const vec3 front_dir = vec3(1, 0, 1).normalized(), up_lateral(0, 1, 0);
      for (std::size_t i = 0; i < 8; ++i) {
        const double phi = limb_angles_deg[i] * pi / 180.0;
        const double along = std::cos(phi) > 0 ? 0.040 : 0.060;  // the heel reaches further back
        L9[i] = c.add(centre + inflate8 * (along * std::cos(phi) * front_dir + 0.027 * std::sin(phi) * up_lateral),
                      w1(ankle));
      }
    }
    const ring8 L10 = foot_ring(0.036, 0.002, 0.052, 0.026, w1(ankle));
    const ring8 L11 = foot_ring(0.076, 0.002, 0.034, 0.028, w2(ankle, 0.5, mtp));
    const ring8 L12 = foot_ring(0.110, 0.002, 0.024, 0.026, w1(mtp));
    const vec3 tip = vec3(0.134, y0 - side * 0.008, 0.011);
    const int toe_tip = c.add(tip, w1(mtp));
    c.tube(root, L1);
    c.tube(L1, L2);
    c.tube(L2, L3);
    c.tube(L3, L4);
    c.tube(L4, L5);
    c.tube(L5, L6);
    c.tube(L6, L7);
    c.tube(L7, L8);
    c.tube(L8, L9);
    c.tube(L9, L10);
    c.tube(L10, L11);
    c.tube(L11, L12);
    c.cap(L12, toe_tip);
  };
  leg(+1, leg_root_l, J::hip_l, J::knee_l, J::ankle_l, J::mtp_l);
  leg(-1, leg_root_r, J::hip_r, J::knee_r, J::ankle_r, J::mtp_r);

  // ---- Arms: 8-vertex rings in the order of arm_angles_deg, azimuth 0 anterior and 90
  // superior (perpendicular to the arm in the frontal plane).
  auto arm = [&](double side, int col_front, int col_mid, int col_back, J shoulder, J elbow, J wrist, P::landmark tip_l) {
    const auto sf = static_cast<std::size_t>(col_front), sm = static_cast<std::size_t>(col_mid),
               sb = static_cast<std::size_t>(col_back);
    const ring8 root{T5[sf], T5[sm], T5[sb], T6[sb], T7[sb], T7[sm], T7[sf], T6[sf]};
    const vec3 S = B.joint(shoulder);
    const vec3 E = abduct(B.joint(elbow), S, side), W = abduct(B.joint(wrist), S, side);
    const auto tp = P::landmark_position(P::index(tip_l), sex);
    const vec3 tip_point = abduct(vec3(tp[0], tp[1], tp[2]), S, side);
    // A ring across the segment a -> b at fraction t. Its breadth (the larger axis, `ratio`
    // times the other) lies along u, the anteroposterior direction: the breadth of the wrist and
    // of the palm, which faces the thigh. Girth grows the superior side more than the inferior
    // one, which faces the trunk (as the thighs' medial sides).
    auto ring_on = [&](const vec3& a, const vec3& b, double t, double circumference, double ratio, double adiposity,
                       const std::vector<influence>& w) {
      const vec3 axis = (b - a).normalized();
      const vec3 u = (vec3::UnitX() - axis * axis.x()).normalized();
      const vec3 sup = axis.cross(u).normalized() * (axis.cross(u).z() > 0 ? 1.0 : -1.0);
      const auto [ra, rb] = ellipse_axes(circumference, ratio);
      const vec3 centre = a + t * (b - a);
      ring8 r{};
      for (std::size_t i = 0; i < 8; ++i) {
        const double phi = arm_angles_deg[i] * pi / 180.0;
        const double fat = 1.0 + adiposity * girth * (1.0 + 0.6 * std::sin(phi));
        r[i] = c.add(centre + inflate8 * fat * (ra * std::cos(phi) * u + rb * std::sin(phi) * sup), w);
      }
      return r;
    };
    const auto& ua = limb("upper_arm");
    const auto& el = limb("elbow");
    const auto& fa = limb("forearm");
    const auto& wr = limb("wrist");
    const auto& pa = limb("palm");
    const double c_ua = ua.circumference.at(sex), c_el = el.circumference.at(sex), c_fa = fa.circumference.at(sex),
                 c_wr = wr.circumference.at(sex), c_pa = pa.circumference.at(sex);
    const ring8 A1 = ring_on(S, E, 0.30, c_ua * 1.12, 1.0, ua.adiposity, w2(shoulder, 0.8, J::thorax));
    const ring8 A2 = ring_on(S, E, 0.50, c_ua, 1.0, ua.adiposity, w1(shoulder));
    const ring8 A3 = ring_on(S, E, 0.80, 0.5 * (c_ua + c_el), 1.0, 0.5 * (ua.adiposity + el.adiposity),
                             w2(shoulder, 0.8, elbow));
    const ring8 A4 = ring_on(S, E, 1.0, c_el, el.breadth_to_depth.at(sex), el.adiposity, w2(shoulder, 0.5, elbow));
    const ring8 A5 = ring_on(E, W, 0.25, c_fa, fa.breadth_to_depth.at(sex), fa.adiposity, w2(elbow, 0.85, shoulder));
    const ring8 A6 = ring_on(E, W, 0.62, 0.5 * (c_fa + c_wr), 1.25, 0.5 * (fa.adiposity + wr.adiposity), w1(elbow));
    const ring8 A7 = ring_on(E, W, 1.0, c_wr, wr.breadth_to_depth.at(sex), wr.adiposity, w2(elbow, 0.5, wrist));
    const ring8 A8 = ring_on(W, tip_point, 0.35, c_pa, pa.breadth_to_depth.at(sex), pa.adiposity, w1(wrist));
    const ring8 A9 = ring_on(W, tip_point, 0.85, c_pa * 0.95, 3.4, pa.adiposity, w1(wrist));
    // Subdivision rounds the cap off: its centre goes beyond the fingertip so that the surface
    // reaches it.
    const int tip = T6[sm] = c.add(W + 1.22 * (tip_point - W), w1(wrist));
    c.tube(root, A1);
    c.tube(A1, A2);
    c.tube(A2, A3);
    c.tube(A3, A4);
    c.tube(A4, A5);
    c.tube(A5, A6);
    c.tube(A6, A7);
    c.tube(A7, A8);
    c.tube(A8, A9);
    c.cap(A9, tip);
  };
  arm(+1, 2, 3, 4, J::shoulder_l, J::elbow_l, J::wrist_l, P::landmark::fingertip_l);
  arm(-1, 10, 9, 8, J::shoulder_r, J::elbow_r, J::wrist_r, P::landmark::fingertip_r);

  // ---- Neck and head: 8-vertex rings (limb_angles_deg, azimuth from anterior to the left).
  const ring8 neck_root{T7[1], T7[0], T7[11], I3, T7[7], T7[6], T7[5], I1};
  const auto [na, nb] = ellipse_axes(neck_t.circumference.at(sex) * neck_g, neck_t.breadth_to_depth.at(sex));
  auto head_ring = [&](double x_centre, double semi_x_front, double semi_x_back, double semi_y, double z_front,
                       double z_back, const std::vector<influence>& w) {
    ring8 r{};
    for (std::size_t i = 0; i < 8; ++i) {
      const double phi = limb_angles_deg[i] * pi / 180.0;
      const double cx = std::cos(phi), sy = std::sin(phi);
      const double semi_x = cx >= 0 ? semi_x_front : semi_x_back;
      const double z = 0.5 * (z_front + z_back) + 0.5 * (z_front - z_back) * cx;
      r[i] = c.add(vec3(x_centre + inflate8 * semi_x * cx, inflate8 * semi_y * sy, z), w);
    }
    return r;
  };
  const ring8 N1 = head_ring(-0.012, nb, nb, na, 0.855, 0.868, w1(J::neck));
  const ring8 N2 = head_ring(-0.004, 0.052, 0.040, 0.040, 0.872, 0.893, w2(J::neck, 0.5, J::head));
  const auto& head_t = trunk("head");
  const double head_g = B.girth_factor(head_t.adiposity);
  const auto [ha, hb] = ellipse_axes(head_t.circumference.at(sex) * head_g, head_t.breadth_to_depth.at(sex));
  const double hx = head_t.x_centre;
  const ring8 H1 = head_ring(hx, 0.88 * hb, 0.92 * hb, 0.90 * ha, 0.898, 0.905, w1(J::head));
  const ring8 H2 = head_ring(hx, 1.00 * hb, 0.98 * hb, 0.97 * ha, 0.922, 0.922, w1(J::head));
  const ring8 H3 = head_ring(hx, 0.96 * hb, 1.00 * hb, 1.00 * ha, 0.950, 0.950, w1(J::head));
  const ring8 H4 = head_ring(hx, 0.80 * hb, 0.88 * hb, 0.88 * ha, 0.975, 0.972, w1(J::head));
  const auto ht = P::landmark_position(P::index(P::landmark::head_top), sex);
  const int top = c.add(vec3(ht[0], ht[1], ht[2]), w1(J::head));
  c.tube(neck_root, N1);
  c.tube(N1, N2);
  c.tube(N2, H1);
  c.tube(H1, H2);
  c.tube(H2, H3);
  c.tube(H3, H4);
  c.cap(H4, top);
  return c;
}

/// The tables' position (H = 1, rest pose: the fingertips abducted with the arm) of landmark l.
[[nodiscard]] inline Eigen::Vector3d rest_landmark(int l, double sex) {
  namespace P = proportions;
  using L = P::landmark;
  const auto p = P::landmark_position(l, sex);
  Eigen::Vector3d x(p[0], p[1], p[2]);
  if (l == P::index(L::fingertip_l) || l == P::index(L::fingertip_r)) {
    const bool left = l == P::index(L::fingertip_l);
    const auto sh = P::joint_position(P::index(left ? P::joint::shoulder_l : P::joint::shoulder_r), sex);
    x = abduct(x, Eigen::Vector3d(sh[0], sh[1], sh[2]), left ? 1.0 : -1.0);
  }
  return x;
}

/// The vertex of the neutral body (u0: columns 0-2 of `basis`) nearest to p.
[[nodiscard]] inline index_t nearest_vertex(const MatXRowMajor<double>& basis, const Eigen::Vector3d& p) {
  index_t best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (index_t v = 0; v < basis.rows(); ++v) {
    const double d = (basis.block<1, 3>(v, 0).transpose() - p).squaredNorm();
    if (d < best_d) best_d = d, best = v;
  }
  return best;
}

/// Depth (H = 1) of soft tissue over a surface landmark: the landmark is a point of the body this
/// far under its skin (about 5 mm at 1.70 m), so that a keypoint lies inside the body's silhouette
/// in every view and not on its outline.
inline constexpr double landmark_skin_depth = 0.003;
/// Radius (H = 1, about 2.5 cm) of the skin patch that a landmark's correction moves.
inline constexpr double landmark_patch_radius = 0.015;

/// Moves the skin over the surface landmarks the subdivided surface does not reach (the option
/// procedural_options::cover_landmarks). A subdivision
/// surface lies inside its cage, and the cage has no nose and a blunt heel, so that the pronasale
/// and the heel's posterior point (the keypoints Nose and *Heel, which the kinematic model's markers
/// and hence a synthetic capture's keypoints sit on) were 7-10 mm outside the skin: a camera saw
/// them off the body's silhouette. Each landmark (but head_top, a vertex by the definition of
/// stature, and the fingertips, no keypoint, the tip of the arm's cap) less than landmark_skin_depth under the skin of its nearest vertex v (depth measured
/// along v's normal) gets v moved to the landmark plus that depth along the normal, the skin
/// around it following with the smooth weight (1 - (r / R)^2)^2 of the rest distance r to v. The
/// correction is solved at the female and male corners (g = 0) and applied to u0 and us, so it does
/// not depend on girth; the bilinear family stays bilinear.
inline void cover_landmarks(MatXRowMajor<double>& basis, const mesh::quad_list& quads) {
  namespace P = proportions;
  const index_t V = basis.rows();
  RowsX3<double> normal = RowsX3<double>::Zero(V, 3);
  for (index_t q = 0; q < quads.rows(); ++q) {
    const auto at = [&](int i) -> Eigen::Vector3d { return basis.block<1, 3>(quads(q, i), 0).transpose(); };
    const Eigen::Vector3d n = (at(2) - at(0)).cross(at(3) - at(1));  // area-weighted, outward
    for (int i = 0; i < 4; ++i) normal.row(quads(q, i)) += n.transpose();
  }
  normal.rowwise().normalize();
  for (int l = 0; l < P::landmark_count; ++l) {
    using L = P::landmark;
    if (l == P::index(L::head_top) || l == P::index(L::fingertip_l) || l == P::index(L::fingertip_r)) continue;
    const index_t v = nearest_vertex(basis, rest_landmark(l, 0.0));
    const Eigen::Vector3d n = normal.row(v).transpose();
    std::array<Eigen::Vector3d, 2> d{};  // female, male
    bool shallow = false;
    for (int c = 0; c < 2; ++c) {
      const double sex = c == 0 ? -1.0 : 1.0;
      const Eigen::Vector3d at = (basis.block<1, 3>(v, 0) + sex * basis.block<1, 3>(v, 6)).transpose();
      const Eigen::Vector3d target = rest_landmark(l, sex);
      shallow = shallow || (at - target).dot(n) < landmark_skin_depth;
      d[static_cast<std::size_t>(c)] = target + landmark_skin_depth * n - at;
    }
    if (!shallow) continue;
    const Eigen::Vector3d centre = basis.block<1, 3>(v, 0).transpose();
    for (index_t u = 0; u < V; ++u) {
      const double r2 = (basis.block<1, 3>(u, 0).transpose() - centre).squaredNorm() /
                        (landmark_patch_radius * landmark_patch_radius);
      if (r2 >= 1) continue;
      const double w = (1 - r2) * (1 - r2);
      basis.block<1, 3>(u, 0) += (w * 0.5 * (d[0] + d[1])).transpose();
      basis.block<1, 3>(u, 6) += (w * 0.5 * (d[1] - d[0])).transpose();
    }
  }
}

}  // namespace detail::procedural

/// Builds the procedural body (see the top of this header). Real = float or double.
template <RealScalar Real = double>
[[nodiscard]] body_model<Real> make_procedural_body(const procedural_options& options = {}) {
  namespace D = detail::procedural;
  namespace P = proportions;
  MBK_EXPECTS(options.subdivision_levels >= 0 && options.subdivision_levels <= 4, "subdivision_levels",
              options.subdivision_levels, "expected 0 to 4");
  // The four corner bodies: (sex, girth) = (-1, 0), (-1, 1), (+1, 0), (+1, 1).
  const D::cage f0 = D::build_cage(-1, 0), f1 = D::build_cage(-1, 1), m0 = D::build_cage(+1, 0),
                m1 = D::build_cage(+1, 1);
  const index_t n = static_cast<index_t>(f0.points.size());
  MBK_EXPECTS(f1.points.size() == f0.points.size() && m0.points.size() == f0.points.size() &&
                  m1.points.size() == f0.points.size() && f0.quads.size() == m1.quads.size(),
              "procedural cage", n, "expected the same topology for every corner body");
  // Bases at H = 1 (columns: u0, ug, us, ugs; 3 coordinates each): bilinear in (g, s).
  MatXRowMajor<double> basis(n, 12);
  for (index_t v = 0; v < n; ++v) {
    const auto vi = static_cast<std::size_t>(v);
    const Eigen::Vector3d F0 = f0.points[vi], F1 = f1.points[vi], M0 = m0.points[vi], M1 = m1.points[vi];
    const Eigen::Vector3d dF = F1 - F0, dM = M1 - M0;
    basis.block<1, 3>(v, 0) = (0.5 * (F0 + M0)).transpose();
    basis.block<1, 3>(v, 3) = (0.5 * (dF + dM)).transpose();
    basis.block<1, 3>(v, 6) = (0.5 * (M0 - F0)).transpose();
    basis.block<1, 3>(v, 9) = (0.5 * (dM - dF)).transpose();
  }
  MatXRowMajor<double> weights = MatXRowMajor<double>::Zero(n, P::joint_count);
  for (index_t v = 0; v < n; ++v)
    for (const auto& w : f0.weights[static_cast<std::size_t>(v)]) weights(v, w.joint) += w.weight;
  mesh::quad_list quads(static_cast<index_t>(f0.quads.size()), 4);
  for (std::size_t q = 0; q < f0.quads.size(); ++q)
    for (int i = 0; i < 4; ++i) quads(static_cast<index_t>(q), i) = f0.quads[q][static_cast<std::size_t>(i)];
  // Consistent outward orientation on the cage (subdivision keeps it).
  RowsX3<double> cage_points(n, 3);
  for (index_t v = 0; v < n; ++v) cage_points.row(v) = basis.block<1, 3>(v, 0);
  MBK_EXPECTS(mesh::orient_consistently(quads), "procedural cage", "non-orientable", "expected an orientable cage");
  mesh::orient_outward(quads, cage_points);
  // Subdivide the bases and the weights together.
  for (int level = 0; level < options.subdivision_levels; ++level) {
    const mesh::subdivision s = mesh::catmull_clark(quads, basis.rows());
    basis = (s.op * basis).eval();
    weights = (s.op * weights).eval();
    quads = s.quads;
  }
  const index_t V = basis.rows();
  // Exact stature: stretch z (affine, on every basis: the offset belongs to u0) so that the
  // lowest vertex is at 0 and the highest at 1 x H.
  const double zmin = basis.col(2).minCoeff(), zmax = basis.col(2).maxCoeff();
  const double alpha = 1.0 / (zmax - zmin);
  for (int b = 0; b < 4; ++b) basis.col(3 * b + 2) *= alpha;
  basis.col(2).array() -= zmin * alpha;
  if (options.cover_landmarks) D::cover_landmarks(basis, quads);

  body_model<Real> m;
  m.name = "procedural";
  const double Href = procedural_reference_stature;
  m.template_vertices.resize(V, 3);
  m.shape_dirs.resize(3 * V, 4);
  for (index_t v = 0; v < V; ++v)
    for (int c = 0; c < 3; ++c) {
      m.template_vertices(v, c) = static_cast<Real>(Href * basis(v, c));
      for (int b = 0; b < 4; ++b) m.shape_dirs(3 * v + c, b) = static_cast<Real>(basis(v, 3 * b + c));
    }
  // Joints: the proportion tables, arms abducted into the rest pose; linear in (H, H s).
  const int K = P::joint_count;
  m.joint_template.resize(K, 3);
  m.joint_shape_dirs = MatXRowMajor<Real>::Zero(3 * K, 4);
  auto rest_joint = [&](int j, double sex) {
    const auto p = P::joint_position(j, sex);
    Eigen::Vector3d x(p[0], p[1], p[2]);
    using J = P::joint;
    const bool left_arm = j == P::index(J::elbow_l) || j == P::index(J::wrist_l);
    const bool right_arm = j == P::index(J::elbow_r) || j == P::index(J::wrist_r);
    if (left_arm || right_arm) {
      const auto s = P::joint_position(P::index(left_arm ? J::shoulder_l : J::shoulder_r), sex);
      x = D::abduct(x, Eigen::Vector3d(s[0], s[1], s[2]), left_arm ? 1.0 : -1.0);
    }
    return x;
  };
  for (int j = 0; j < K; ++j) {
    const Eigen::Vector3d F = rest_joint(j, -1), M = rest_joint(j, +1);
    const Eigen::Vector3d u0 = 0.5 * (F + M), us = 0.5 * (M - F);
    for (int c = 0; c < 3; ++c) {
      m.joint_template(j, c) = static_cast<Real>(Href * u0[c]);
      m.joint_shape_dirs(3 * j + c, 0) = static_cast<Real>(u0[c]);
      m.joint_shape_dirs(3 * j + c, 2) = static_cast<Real>(us[c]);
    }
    m.joint_names.emplace_back(P::joints[static_cast<std::size_t>(j)].name);
    m.parents.push_back(P::joints[static_cast<std::size_t>(j)].parent);
  }
  m.weights = skinning_weights<Real>::from_dense(weights, 1e-6);
  m.weights.normalize();
  m.faces = mesh::triangulate(quads);
  m.shape_names = {"stature_offset", "stature_x_girth", "stature_x_sex", "stature_x_girth_x_sex"};
  // Landmarks: the vertices nearest to the tables' landmarks on the neutral body.
  for (int l = 0; l < P::landmark_count; ++l)
    m.landmarks.push_back({std::string(P::landmarks[static_cast<std::size_t>(l)].name), D::nearest_vertex(basis, D::rest_landmark(l, 0.0))});
  m.validate();
  return m;
}

}  // namespace mbk::body
