#pragma once
// A second-order Taylor number: a value with its first and second derivative along one parameter
// t, x(t) ~ v + d t + dd t^2 / 2. Arithmetic and the math functions propagate both derivatives
// exactly (Leibniz and chain rules, e.g. (ab)'' = a'' b + 2 a' b' + a b'', f(a)'' = f'(a) a'' +
// f''(a) a'^2), so running forward kinematics on q(t) = q + qdot t + qddot t^2 / 2 yields the exact
// velocities and accelerations of every body, including the terms from nonlinear coordinate
// functions (OpenSim's knee translations as splines of the knee angle) that a hand-written
// velocity recursion would have to derive joint type by joint type. It models mbk::Scalar
// (comparisons look at the value only), so every generic kernel accepts it.

#include <cmath>
#include <ostream>

#include "mbk/core/scalar.hpp"

namespace mbk::kinetics {

template <RealScalar T = double>
struct taylor2 {
  T v = T(0);   ///< value
  T d = T(0);   ///< first derivative
  T dd = T(0);  ///< second derivative

  taylor2() = default;
  explicit taylor2(T value, T first = T(0), T second = T(0)) : v(value), d(first), dd(second) {}

  friend taylor2 operator+(const taylor2& a, const taylor2& b) { return taylor2(a.v + b.v, a.d + b.d, a.dd + b.dd); }
  friend taylor2 operator-(const taylor2& a, const taylor2& b) { return taylor2(a.v - b.v, a.d - b.d, a.dd - b.dd); }
  friend taylor2 operator-(const taylor2& a) { return taylor2(-a.v, -a.d, -a.dd); }
  friend taylor2 operator*(const taylor2& a, const taylor2& b) {
    return taylor2(a.v * b.v, a.d * b.v + a.v * b.d, a.dd * b.v + T(2) * a.d * b.d + a.v * b.dd);
  }
  // q = a / b  <=>  q b = a: q' = (a' - q b') / b, q'' = (a'' - 2 q' b' - q b'') / b.
  friend taylor2 operator/(const taylor2& a, const taylor2& b) {
    const T q = a.v / b.v, qd = (a.d - q * b.d) / b.v;
    return taylor2(q, qd, (a.dd - T(2) * qd * b.d - q * b.dd) / b.v);
  }
  taylor2& operator+=(const taylor2& b) { return *this = *this + b; }
  taylor2& operator-=(const taylor2& b) { return *this = *this - b; }
  taylor2& operator*=(const taylor2& b) { return *this = *this * b; }
  taylor2& operator/=(const taylor2& b) { return *this = *this / b; }
  friend bool operator<(const taylor2& a, const taylor2& b) { return a.v < b.v; }
  friend bool operator>(const taylor2& a, const taylor2& b) { return a.v > b.v; }
  friend bool operator<=(const taylor2& a, const taylor2& b) { return a.v <= b.v; }
  friend bool operator>=(const taylor2& a, const taylor2& b) { return a.v >= b.v; }
  friend bool operator==(const taylor2& a, const taylor2& b) { return a.v == b.v; }
  friend std::ostream& operator<<(std::ostream& os, const taylor2& a) {
    return os << a.v << " [" << a.d << ", " << a.dd << "]";
  }

  /// f(a) from f(v), f'(v), f''(v).
  [[nodiscard]] static taylor2 chain(const taylor2& a, T f, T f1, T f2) {
    return taylor2(f, f1 * a.d, f1 * a.dd + f2 * a.d * a.d);
  }
  friend taylor2 sqrt(const taylor2& a) {
    using std::sqrt;
    const T s = sqrt(a.v);
    return chain(a, s, T(0.5) / s, T(-0.25) / (s * a.v));
  }
  friend taylor2 sin(const taylor2& a) {
    using std::cos;
    using std::sin;
    const T s = sin(a.v), c = cos(a.v);
    return chain(a, s, c, -s);
  }
  friend taylor2 cos(const taylor2& a) {
    using std::cos;
    using std::sin;
    const T s = sin(a.v), c = cos(a.v);
    return chain(a, c, -s, -c);
  }
  friend taylor2 exp(const taylor2& a) {
    using std::exp;
    const T e = exp(a.v);
    return chain(a, e, e, e);
  }
  friend taylor2 tanh(const taylor2& a) {
    using std::tanh;
    const T t = tanh(a.v), s = T(1) - t * t;
    return chain(a, t, s, T(-2) * t * s);
  }
  friend taylor2 abs(const taylor2& a) { return a.v < T(0) ? -a : a; }
  // theta = atan2(y, x): theta' = N / D with N = x y' - y x', D = x^2 + y^2, and
  // theta'' = (N' D - N D') / D^2 with N' = x y'' - y x'', D' = 2 (x x' + y y').
  friend taylor2 atan2(const taylor2& y, const taylor2& x) {
    using std::atan2;
    const T D = x.v * x.v + y.v * y.v, N = x.v * y.d - y.v * x.d;
    const T N1 = x.v * y.dd - y.v * x.dd, D1 = T(2) * (x.v * x.d + y.v * y.d);
    return taylor2(atan2(y.v, x.v), N / D, (N1 * D - N * D1) / (D * D));
  }
};

}  // namespace mbk::kinetics
