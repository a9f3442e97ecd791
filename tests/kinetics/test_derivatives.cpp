// Filtered differentiation of coordinates: the natural quintic spline (vs scipy), OpenSim's
// low-pass filter (vs scipy), padding, and every method recovering derivatives of analytic motions.
#include <catch2/catch.hpp>

#include <cmath>
#include <numbers>
#include <random>
#include <span>
#include <vector>

#include "mbk/filter/opensim_signal.hpp"
#include "mbk/interp/quintic_spline.hpp"
#include "mbk/kinetics/coordinate_derivatives.hpp"
#include "reference/kinetics_reference.hpp"
#include "support/random.hpp"

using namespace mbk;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
namespace ref = mbk::test::kinetics_ref;

namespace {
template <std::size_t N>
std::span<const double> sp(const double (&a)[N]) {
  return {a, N};
}

template <std::size_t NX, std::size_t NQ>
void check_quintic(const double (&x)[NX], const double (&y)[NX], const double (&q)[NQ], const double (&d0)[NQ],
                   const double (&d1)[NQ], const double (&d2)[NQ], const double (&d3)[NQ]) {
  const quintic_spline s(sp(x), sp(y));
  double scale = 0;
  for (const double v : y) scale = std::max(scale, std::abs(v));
  for (std::size_t i = 0; i < NQ; ++i) {
    CAPTURE(NX, i, q[i]);
    const auto d = s.evaluate(q[i]);
    CHECK_THAT(d.value, WithinAbs(d0[i], 1e-10 * scale));
    CHECK_THAT(d.first, WithinAbs(d1[i], 1e-9 * scale));
    CHECK_THAT(d.second, WithinAbs(d2[i], 1e-8 * scale));
    CHECK_THAT(d.third, WithinAbs(d3[i], 1e-7 * scale));
  }
}
}  // namespace

TEST_CASE("Natural quintic spline equals scipy make_interp_spline(k=5, S'''=S''''=0 at both ends)") {
  check_quintic(ref::quintic0_x, ref::quintic0_y, ref::quintic0_q, ref::quintic0_d0, ref::quintic0_d1, ref::quintic0_d2,
                ref::quintic0_d3);
  check_quintic(ref::quintic1_x, ref::quintic1_y, ref::quintic1_q, ref::quintic1_d0, ref::quintic1_d1, ref::quintic1_d2,
                ref::quintic1_d3);
  check_quintic(ref::quintic2_x, ref::quintic2_y, ref::quintic2_q, ref::quintic2_d0, ref::quintic2_d1, ref::quintic2_d2,
                ref::quintic2_d3);
  check_quintic(ref::quintic3_x, ref::quintic3_y, ref::quintic3_q, ref::quintic3_d0, ref::quintic3_d1, ref::quintic3_d2,
                ref::quintic3_d3);
}

TEST_CASE("Natural quintic spline reproduces quadratics exactly and continues them outside the knots") {
  const auto seed = GENERATE(take(20, random(1u, 1000000u)));
  CAPTURE(seed);
  std::mt19937 rng(seed);
  std::vector<double> x{test::uniform(rng, -1, 1)}, y;
  for (int i = 1; i < 9; ++i) x.push_back(x.back() + test::uniform(rng, 0.01, 1.0));
  const double a = test::uniform(rng, -2, 2), b = test::uniform(rng, -2, 2), c = test::uniform(rng, -2, 2);
  for (const double v : x) y.push_back(a + b * v + c * v * v);
  const quintic_spline s(x, y);
  for (const double t : {x.front() - 0.5, x.front(), 0.5 * (x[2] + x[3]), x.back(), x.back() + 0.7}) {
    const auto d = s.evaluate(t);
    CHECK_THAT(d.value, WithinAbs(a + b * t + c * t * t, 1e-11));
    CHECK_THAT(d.first, WithinAbs(b + 2 * c * t, 1e-10));
    CHECK_THAT(d.second, WithinAbs(2 * c, 1e-9));
  }
  CHECK_THROWS_AS(quintic_spline(std::vector<double>{0, 1}, std::vector<double>{0, 1}), mbk::invalid_argument);
  CHECK_THROWS_AS(quintic_spline(std::vector<double>{0, 1, 1}, std::vector<double>{0, 1, 2}), mbk::invalid_argument);
  CHECK_THROWS_AS(quintic_spline(std::vector<double>{0, 1, 2}, std::vector<double>{0, NAN, 2}), mbk::invalid_argument);
  CHECK(std::isnan(s(std::nan(""))));
}

TEST_CASE("OpenSim's third-order low-pass equals scipy butter(3) + lfilter with OpenSim's start-up") {
  const auto c = opensim_lowpass_coefficients(ref::lowpass_dt, ref::lowpass_fc);
  for (std::size_t i = 0; i < 4; ++i) {
    CHECK_THAT(c.a[i], WithinRel(ref::lowpass_b[i], 1e-12));  // OpenSim's a is scipy's b
    CHECK_THAT(c.b[i], WithinAbs(ref::lowpass_a[i], 1e-12));
  }
  const Eigen::Map<const VecX<double>> x(ref::lowpass_in, std::size(ref::lowpass_in));
  const VecX<double> y = opensim_lowpass_iir(x, ref::lowpass_dt, ref::lowpass_fc);
  for (index_t i = 0; i < y.size(); ++i) CHECK_THAT(y[i], WithinAbs(ref::lowpass_out[i], 1e-11));
  CHECK_THROWS_AS(opensim_lowpass_iir(VecX<double>::Zero(3), 0.01, 6.0), mbk::invalid_argument);
  CHECK_THROWS_AS(opensim_lowpass_coefficients(0.0, 6.0), mbk::invalid_argument);
}

TEST_CASE("Odd reflection padding keeps the end values and slopes (Signal::Pad)") {
  const VecX<double> x = (VecX<double>(5) << 1, 2, 4, 7, 11).finished();
  const VecX<double> p = odd_reflect_pad(x, 2);
  const VecX<double> expected = (VecX<double>(9) << -2, 0, 1, 2, 4, 7, 11, 15, 18).finished();
  CHECK(p == expected);
  CHECK_THROWS_AS(odd_reflect_pad(x, 5), mbk::invalid_argument);
}

namespace {
// q(t) = A sin(w t + phi) + B t, with analytic derivatives.
struct sinusoid {
  double A, w, phi, B;
  [[nodiscard]] double q(double t) const { return A * std::sin(w * t + phi) + B * t; }
  [[nodiscard]] double qd(double t) const { return A * w * std::cos(w * t + phi) + B; }
  [[nodiscard]] double qdd(double t) const { return -A * w * w * std::sin(w * t + phi); }
};

// step: the spacing of the evaluation times (a multiple of the 0.01 s sample interval evaluates at
// the samples only).
void check_method(kinetics::derivative_method method, double tol_q, double tol_qd, double tol_qdd,
                  double step = 0.0437) {
  const auto seed = GENERATE(take(10, random(1u, 1000000u)));
  CAPTURE(seed, static_cast<int>(method));
  std::mt19937 rng(seed);
  // Two columns at 100 Hz for 3 s: a slow sinusoid (in degrees, converted) and a translation.
  const sinusoid s0{test::uniform(rng, 5, 40), 2 * std::numbers::pi * test::uniform(rng, 0.3, 1.2),
                    test::uniform(rng, 0, 6), test::uniform(rng, -5, 5)};
  const sinusoid s1{test::uniform(rng, 0.05, 0.3), 2 * std::numbers::pi * test::uniform(rng, 0.3, 1.2),
                    test::uniform(rng, 0, 6), test::uniform(rng, -1, 1)};
  const index_t n = 301;
  std::vector<double> t(static_cast<std::size_t>(n));
  MatXRowMajor<double> v(n, 2);
  for (index_t i = 0; i < n; ++i) {
    t[static_cast<std::size_t>(i)] = 0.01 * double(i);
    v(i, 0) = s0.q(t[static_cast<std::size_t>(i)]);
    v(i, 1) = s1.q(t[static_cast<std::size_t>(i)]);
  }
  const double deg = std::numbers::pi / 180.0;
  const std::vector<double> factor{deg, 1.0};
  kinetics::derivative_options o;
  o.method = method;
  o.cutoff = 6.0;
  const kinetics::coordinate_trajectories traj(t, v, factor, o);
  // Away from the ends (edge effects of any filter), derivatives match the analytic ones.
  VecX<double> q, qd, qdd;
  for (double time = 0.5; time <= 2.5; time += step) {
    traj.evaluate(time, q, qd, qdd);
    CAPTURE(time);
    CHECK_THAT(q[0], WithinAbs(deg * s0.q(time), tol_q * deg * s0.A));
    CHECK_THAT(qd[0], WithinAbs(deg * s0.qd(time), tol_qd * deg * s0.A * s0.w));
    CHECK_THAT(qdd[0], WithinAbs(deg * s0.qdd(time), tol_qdd * deg * s0.A * s0.w * s0.w));
    CHECK_THAT(qd[1], WithinAbs(s1.qd(time), tol_qd * s1.A * s1.w + 1e-9));
    CHECK_THAT(qdd[1], WithinAbs(s1.qdd(time), tol_qdd * s1.A * s1.w * s1.w));
  }
}
}  // namespace

TEST_CASE("Derivatives of sinusoids are recovered by the OpenSim method (pad, IIR, quintic spline)") {
  // 6 Hz cut-off on a <= 1.2 Hz motion: the filter's gain there is within ~1e-4 of 1 (3rd order
  // twice), so errors are at that level.
  check_method(kinetics::derivative_method::opensim, 2e-3, 3e-3, 5e-3);
}

TEST_CASE("Derivatives of sinusoids are recovered by Butterworth + cubic spline") {
  check_method(kinetics::derivative_method::butterworth_spline, 2e-3, 3e-3, 5e-3);
}

TEST_CASE("Derivatives of sinusoids are recovered by Butterworth + central differences") {
  // Central differences add an O(h^2 w^2) error: (0.01 x 7.5)^2 / 6 ~ 1e-3 on qdot, 5e-4 on qddot.
  // Evaluated at the samples, the method's frames: between samples q is interpolated linearly,
  // whose error h^2 q'' / 8 (~7e-4 A here) is not the differentiation error under test.
  check_method(kinetics::derivative_method::butterworth_central, 2e-3, 4e-3, 6e-3, 0.04);
}

TEST_CASE("OpenSim method: grid of padded, resampled times and OpenSim's frame selection") {
  // Times printed with 8 decimals (as in an IK .mot) are not exactly uniform, so OpenSim resamples
  // the padded series at the smallest step starting from the first padded time.
  std::vector<double> t;
  for (int i = 0; i < 21; ++i) t.push_back(std::round((0.5 + i / 60.0) * 1e8) / 1e8);
  MatXRowMajor<double> v(21, 1);
  for (index_t i = 0; i < 21; ++i) v(i, 0) = std::sin(t[static_cast<std::size_t>(i)]);
  const std::vector<double> factor{1.0};
  const kinetics::coordinate_trajectories traj(t, v, factor);
  const auto grid = traj.sample_times();
  CHECK_THAT(grid.front(), WithinAbs(2 * t[0] - t[10], 1e-15));  // padded by 21 / 2 = 10 samples
  double dt_min = 1.0;
  for (std::size_t i = 1; i < t.size(); ++i) dt_min = std::min(dt_min, t[i] - t[i - 1]);
  CHECK_THAT(grid[1] - grid[0], WithinAbs(dt_min, 1e-15));
  CHECK(grid.back() <= 2 * t.back() - t[t.size() - 11] + 1e-12);
  const auto frames = traj.frames_between(0.55, 0.6);
  CHECK(frames.front() <= 0.55);
  CHECK(frames.front() + dt_min > 0.55);
  CHECK(frames.back() <= 0.6);
  // No filtering (negative cut-off): the raw samples are the grid.
  kinetics::derivative_options raw;
  raw.cutoff = -1;
  const kinetics::coordinate_trajectories unfiltered(t, v, factor, raw);
  CHECK(unfiltered.sample_times().size() == t.size());
  CHECK_THAT(unfiltered.evaluate(t[7]).q[0], WithinAbs(v(7, 0), 1e-14));
}

TEST_CASE("Coordinate trajectories reject bad input") {
  const std::vector<double> t{0, 0.1, 0.2, 0.3, 0.4};
  MatXRowMajor<double> v = MatXRowMajor<double>::Zero(5, 1);
  const std::vector<double> f{1.0};
  v(2, 0) = NAN;
  CHECK_THROWS_AS(kinetics::coordinate_trajectories(t, v, f), mbk::invalid_argument);
  v(2, 0) = 0;
  const std::vector<double> bad_t{0, 0.1, 0.1, 0.3, 0.4};
  CHECK_THROWS_AS(kinetics::coordinate_trajectories(bad_t, v, f), mbk::invalid_argument);
  CHECK_THROWS_AS(kinetics::coordinate_trajectories(t, v, std::vector<double>{}), mbk::invalid_argument);
  kinetics::derivative_options odd;
  odd.method = kinetics::derivative_method::butterworth_spline;
  odd.order = 3;
  CHECK_THROWS_AS(kinetics::coordinate_trajectories(t, v, f, odd), mbk::invalid_argument);
}
