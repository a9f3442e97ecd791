#pragma once
// Volume, surface area, centroid and inertia of the solid a closed triangle mesh encloses.
//
// By the divergence theorem, a volume integral over the solid equals a flux through its surface,
// and for a triangulated surface the sum decomposes into signed tetrahedra (r, a, b, c) spanned by
// a reference point r and each face (a, b, c) (Mirtich, "Fast and accurate computation of
// polyhedral mass properties", J. Graphics Tools 1(2), 1996; the tetrahedral form as in Tonon,
// J. Math. Stat. 1(1), 2004). With a, b, c taken relative to r and d = a . (b x c):
//   V           = sum d / 6
//   int x dV    = sum d / 24  (a + b + c)
//   int x x^T dV = sum d / 120 (a a^T + b b^T + c c^T + s s^T),   s = a + b + c
// (the last is V_tet / 20 (sum_k p_k p_k^T + S S^T) of a tetrahedron with one vertex at 0).
// Faces seen counter-clockwise from outside give V > 0. r is a vertex of the mesh, not the origin,
// so that a mesh far from the origin does not lose digits to cancellation (rigid-motion
// invariance to ~1e-15 relative).
//
// The sums are exact for any closed, consistently oriented surface (self-intersections and
// non-convex caps included: each point is counted with its winding number), so the results are
// exact for polyhedra up to rounding; for a tessellated curved solid they converge to the smooth
// values at the rate of the tessellation (O(h^2) for inscribed meshes).

#include <Eigen/Geometry>
#include <cmath>
#include <type_traits>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/result.hpp"
#include "mbk/core/scalar.hpp"
#include "mbk/mesh/concepts.hpp"
#include "mbk/mesh/topology.hpp"

namespace mbk::mesh {

/// Tag: the caller knows the mesh is closed and consistently oriented (checked once per topology
/// with check_closed_manifold), so the per-frame computation skips the O(F log F) check.
struct assume_closed_t {
  explicit assume_closed_t() = default;
};
inline constexpr assume_closed_t assume_closed{};

/// Mass properties of a solid of uniform density, per unit density (multiply by the density for
/// mass and inertia).
template <class T>
struct solid_properties {
  T volume = T(missing<double>());            ///< > 0
  Vec3<T> centroid = Vec3<T>::Constant(T(missing<double>()));
  /// Second moment of the volume about the centroid: int (x - c)(x - c)^T dV.
  Mat3<T> second_moment = Mat3<T>::Constant(T(missing<double>()));

  /// Inertia tensor about the centroid for a density rho: rho (tr(S) I - S).
  [[nodiscard]] Mat3<T> inertia(T density) const {
    return density * (Mat3<T>::Identity() * second_moment.trace() - second_moment);
  }
  [[nodiscard]] T mass(T density) const { return density * volume; }
};

/// Running sums of the signed-tetrahedron integrals about a reference point. add() the faces of a
/// closed surface (in any order, in any number of calls), then read the properties.
template <class S>
class volume_integrals {
 public:
  explicit volume_integrals(const Vec3<S>& reference = Vec3<S>::Zero()) : ref_(reference) {}

  [[nodiscard]] const Vec3<S>& reference() const noexcept { return ref_; }

  /// Adds the signed tetrahedron (reference, a, b, c). Inlined: it is the whole inner loop of
  /// the per-face passes, which GCC otherwise calls out of line.
  [[gnu::always_inline]] void add(const Vec3<S>& pa, const Vec3<S>& pb, const Vec3<S>& pc) {
    const Vec3<S> a = pa - ref_, b = pb - ref_, c = pc - ref_;
    const S d = a.dot(b.cross(c));
    const Vec3<S> s = a + b + c;
    v6_ += d;
    m24_ += d * s;
    // Symmetric: xx, yy, zz, xy, yz, zx.
    for (int k = 0; k < 3; ++k) c120_[k] += d * (a[k] * a[k] + b[k] * b[k] + c[k] * c[k] + s[k] * s[k]);
    for (int k = 0; k < 3; ++k) {
      const int l = (k + 1) % 3;
      c120_[3 + k] += d * (a[k] * a[l] + b[k] * b[l] + c[k] * c[l] + s[k] * s[l]);
    }
  }

  /// Adds the faces face_at(k), k in [0, n), of (vertices, faces): add() on each, but for
  /// double sums two faces at a time in the two lanes of a SIMD register (structure of arrays:
  /// one register per coordinate and per sum, all ten sums held in registers, no branch per
  /// face), the lanes summed at the end: the same sums in another order, the results differ from
  /// add()'s in the last bits only. GCC / Clang vector extensions: Eigen's fixed-size arrays
  /// compiled to code twice as slow here (GCC 12, SSE2).
  template <PointRange Vertices, TriangleRange Faces, class FaceAt>
  void add_faces(const Vertices& vertices, const Faces& faces, index_t n, FaceAt face_at) {
    index_t k = 0;
#if defined(__GNUC__)
    if constexpr (std::is_same_v<S, double>) {
      using L = double __attribute__((vector_size(16)));
      L v6{}, mx{}, my{}, mz{}, cxx{}, cyy{}, czz{}, cxy{}, cyz{}, czx{};
      const L rx = {ref_[0], ref_[0]}, ry = {ref_[1], ref_[1]}, rz = {ref_[2], ref_[2]};
      for (; k + 2 <= n; k += 2) {
        const auto t = triangle_at(faces, face_at(k)), u = triangle_at(faces, face_at(k + 1));
        const Vec3<S> a0 = point_at<S>(vertices, t[0]), b0 = point_at<S>(vertices, t[1]), c0 = point_at<S>(vertices, t[2]);
        const Vec3<S> a1 = point_at<S>(vertices, u[0]), b1 = point_at<S>(vertices, u[1]), c1 = point_at<S>(vertices, u[2]);
        const L ax = L{a0[0], a1[0]} - rx, ay = L{a0[1], a1[1]} - ry, az = L{a0[2], a1[2]} - rz;
        const L bx = L{b0[0], b1[0]} - rx, by = L{b0[1], b1[1]} - ry, bz = L{b0[2], b1[2]} - rz;
        const L cx = L{c0[0], c1[0]} - rx, cy = L{c0[1], c1[1]} - ry, cz = L{c0[2], c1[2]} - rz;
        const L d = ax * (by * cz - bz * cy) + ay * (bz * cx - bx * cz) + az * (bx * cy - by * cx);
        const L sx = ax + bx + cx, sy = ay + by + cy, sz = az + bz + cz;
        v6 += d;
        mx += d * sx, my += d * sy, mz += d * sz;
        cxx += d * (ax * ax + bx * bx + cx * cx + sx * sx);
        cyy += d * (ay * ay + by * by + cy * cy + sy * sy);
        czz += d * (az * az + bz * bz + cz * cz + sz * sz);
        cxy += d * (ax * ay + bx * by + cx * cy + sx * sy);
        cyz += d * (ay * az + by * bz + cy * cz + sy * sz);
        czx += d * (az * ax + bz * bx + cz * cx + sz * sx);
      }
      v6_ += v6[0] + v6[1];
      m24_ += Vec3<S>(mx[0] + mx[1], my[0] + my[1], mz[0] + mz[1]);
      const L c[6] = {cxx, cyy, czz, cxy, cyz, czx};
      for (int i = 0; i < 6; ++i) c120_[i] += c[i][0] + c[i][1];
    }
#endif
    for (; k < n; ++k) {  // the remainder, and every face for other scalar types
      const auto t = triangle_at(faces, face_at(k));
      add(point_at<S>(vertices, t[0]), point_at<S>(vertices, t[1]), point_at<S>(vertices, t[2]));
    }
  }

  /// Adds another set of sums taken about the same reference point.
  void merge(const volume_integrals& o) {
    v6_ += o.v6_;
    m24_ += o.m24_;
    for (int k = 0; k < 6; ++k) c120_[k] += o.c120_[k];
  }

  /// Signed volume: positive when the faces are counter-clockwise seen from outside.
  [[nodiscard]] S signed_volume() const { return v6_ / S(6); }

  /// Volume, centroid and second moment, orientation-independent (an inside-out mesh gives the
  /// same solid). NaN when the volume is zero.
  template <class T = S>
  [[nodiscard]] solid_properties<T> properties() const {
    solid_properties<T> out;
    if (!(v6_ != S(0))) return out;
    const S sign = v6_ < S(0) ? S(-1) : S(1);
    const S v = sign * v6_ / S(6);
    const Vec3<S> first = sign * m24_ / S(24);
    const Vec3<S> offset = first / v;  // centroid - reference
    Mat3<S> c;
    for (int k = 0; k < 3; ++k) {
      const int l = (k + 1) % 3;
      c(k, k) = sign * c120_[k] / S(120);
      c(k, l) = c(l, k) = sign * c120_[3 + k] / S(120);
    }
    // Parallel-axis theorem: moments about the centroid.
    const Mat3<S> about_centroid = c - v * offset * offset.transpose();
    out.volume = T(v);
    out.centroid = (ref_ + offset).template cast<T>();
    out.second_moment = about_centroid.template cast<T>();
    return out;
  }

 private:
  Vec3<S> ref_;
  S v6_{0};
  Vec3<S> m24_ = Vec3<S>::Zero();
  S c120_[6] = {S(0), S(0), S(0), S(0), S(0), S(0)};
};

namespace detail {
template <PointRange Vertices, TriangleRange Faces>
[[nodiscard]] auto integrate(const Vertices& vertices, const Faces& faces) {
  using S = accumulator_t<point_scalar_t<Vertices>>;
  const index_t nf = count_of(faces);
  volume_integrals<S> acc(nf > 0 ? point_at<S>(vertices, triangle_at(faces, 0)[0]) : Vec3<S>::Zero());
  acc.add_faces(vertices, faces, nf, [](index_t f) { return f; });
  return acc;
}
}  // namespace detail

/// Signed volume (1/6) sum a . (b x c): the enclosed volume when the mesh is closed and oriented
/// outward, its negative when oriented inward. Not checked: see mass_properties() for that.
template <PointRange Vertices, TriangleRange Faces>
[[nodiscard]] auto signed_volume(const Vertices& vertices, const Faces& faces) {
  using S = accumulator_t<point_scalar_t<Vertices>>;
  const index_t nf = count_of(faces);
  if (nf == 0) return S(0);
  const Vec3<S> ref = point_at<S>(vertices, triangle_at(faces, 0)[0]);
  S v6(0);
  for (index_t f = 0; f < nf; ++f) {
    const auto t = triangle_at(faces, f);
    const Vec3<S> a = point_at<S>(vertices, t[0]) - ref, b = point_at<S>(vertices, t[1]) - ref,
                  c = point_at<S>(vertices, t[2]) - ref;
    v6 += a.dot(b.cross(c));
  }
  return v6 / S(6);
}

/// Total area of the faces (defined for open meshes too).
template <PointRange Vertices, TriangleRange Faces>
[[nodiscard]] auto surface_area(const Vertices& vertices, const Faces& faces) {
  using S = accumulator_t<point_scalar_t<Vertices>>;
  using std::sqrt;
  S twice(0);
  const index_t nf = count_of(faces);
  for (index_t f = 0; f < nf; ++f) {
    const auto t = triangle_at(faces, f);
    const Vec3<S> a = point_at<S>(vertices, t[0]);
    const S n2 = (point_at<S>(vertices, t[1]) - a).cross(point_at<S>(vertices, t[2]) - a).squaredNorm();
    if (n2 > S(0)) twice += sqrt(n2);  // degenerate faces add nothing (and no 0/0 derivative)
  }
  return twice / S(2);
}

/// Volume, centroid and second moment of the enclosed solid, without the topology check.
template <PointRange Vertices, TriangleRange Faces>
[[nodiscard]] auto mass_properties(const Vertices& vertices, const Faces& faces, assume_closed_t) {
  using T = point_scalar_t<Vertices>;
  return detail::integrate(vertices, faces).template properties<T>();
}

/// Volume, centroid and second moment of the enclosed solid. The status is the closed-manifold
/// check's (the value is NaN unless ok), or mesh_status::empty when the volume is zero.
template <PointRange Vertices, TriangleRange Faces>
[[nodiscard]] auto mass_properties(const Vertices& vertices, const Faces& faces)
    -> result<solid_properties<point_scalar_t<Vertices>>, mesh_status> {
  const manifold_report rep = check_closed_manifold(faces, count_of(vertices));
  if (!rep.ok()) return {{}, rep.status};
  auto props = mass_properties(vertices, faces, assume_closed);
  if (!(props.volume == props.volume)) return {{}, mesh_status::empty};
  return {props, mesh_status::ok};
}

/// Mass properties of each part of a labelled mesh: face f belongs to part label[f] in
/// [0, parts) (labels < 0 are skipped). Each part must be a closed surface on its own (as the
/// components of split_by_plane's result are). One pass over the faces.
template <PointRange Vertices, TriangleRange Faces, std::ranges::random_access_range Labels>
[[nodiscard]] auto mass_properties_by_label(const Vertices& vertices, const Faces& faces, const Labels& label,
                                            index_t parts) {
  using S = accumulator_t<point_scalar_t<Vertices>>;
  using T = point_scalar_t<Vertices>;
  const index_t nf = count_of(faces);
  MBK_EXPECTS(static_cast<index_t>(std::ranges::size(label)) == nf, "labels", std::ranges::size(label),
              "expected one label per face");
  // The faces grouped by part (a counting sort), so that each part's sums run over a list with
  // one accumulator (volume_integrals::add_faces) instead of a per-face jump between parts, each
  // about a vertex of its own part: a reference far from a small part would leave its second
  // moment about the centroid to a difference of large numbers (the parallel-axis step).
  const auto lb = std::ranges::begin(label);
  std::vector<index_t> start(static_cast<std::size_t>(parts) + 1, 0);
  for (index_t f = 0; f < nf; ++f) {
    const auto l = static_cast<index_t>(lb[f]);
    if (l < 0) continue;
    MBK_EXPECTS(l < parts, "label", l, "expected < parts");
    ++start[static_cast<std::size_t>(l) + 1];
  }
  for (std::size_t l = 0; l < static_cast<std::size_t>(parts); ++l) start[l + 1] += start[l];
  std::vector<index_t> grouped(static_cast<std::size_t>(start.back())), fill(start.begin(), start.end() - 1);
  for (index_t f = 0; f < nf; ++f)
    if (const auto l = static_cast<index_t>(lb[f]); l >= 0) grouped[static_cast<std::size_t>(fill[static_cast<std::size_t>(l)]++)] = f;
  std::vector<solid_properties<T>> out;
  out.reserve(static_cast<std::size_t>(parts));
  for (std::size_t l = 0; l < static_cast<std::size_t>(parts); ++l) {
    const index_t* first = grouped.data() + start[l];
    volume_integrals<S> acc(start[l + 1] > start[l] ? point_at<S>(vertices, triangle_at(faces, first[0])[0]) : Vec3<S>::Zero());
    acc.add_faces(vertices, faces, start[l + 1] - start[l], [first](index_t k) { return first[k]; });
    out.push_back(acc.template properties<T>());
  }
  return out;
}

}  // namespace mbk::mesh
