#pragma once
// A posed body mesh's outer outline in a camera, matched against an observed silhouette: the
// observations of the silhouette fits (body/silhouette_fit.hpp fits the shape to them, the
// pipeline's pelvis stage a pose direction).
//
// The outline of a view is the set of the mesh's contour-generator vertices (on an edge between a
// face turned towards the camera and one turned away) that project onto the outline of the
// rendered model mask (within `band` pixels of it: both mask and background in the window around
// the vertex's pixel), so that contours inside the silhouette (an arm in front of the trunk) are
// left out. Each keeps the rendered mask's own signed distance at its pixel, c_i: a contour vertex
// is not exactly on the outline (a triangle mesh's contour generator zigzags and the outline is
// quantised to pixels), and the observed signed distance taken relative to c_i vanishes exactly
// when the rendered and the observed masks agree. sdf_obs(pi(v_i)) - c_i is the chamfer-type
// silhouette distance of the literature in signed form (negative: the model's outline lies inside
// the observed silhouette).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "mbk/body/fit.hpp"
#include "mbk/core/eigen_types.hpp"
#include "mbk/core/image.hpp"
#include "mbk/render/distance_transform.hpp"
#include "mbk/render/rasterizer.hpp"

namespace mbk::body {

/// The undirected edges of a closed mesh with their two faces (a contour generator is an edge
/// whose faces face opposite ways).
struct edge_faces {
  std::int32_t a, b;
  index_t f0, f1;
};

[[nodiscard]] inline std::vector<edge_faces> mesh_edges(const face_list& faces) {
  struct half {
    std::int32_t lo, hi;
    index_t face;
  };
  std::vector<half> hs;
  hs.reserve(static_cast<std::size_t>(3 * faces.rows()));
  for (index_t f = 0; f < faces.rows(); ++f)
    for (int c = 0; c < 3; ++c) {
      const std::int32_t u = faces(f, c), v = faces(f, (c + 1) % 3);
      hs.push_back({std::min(u, v), std::max(u, v), f});
    }
  std::sort(hs.begin(), hs.end(), [](const half& x, const half& y) { return x.lo != y.lo ? x.lo < y.lo : x.hi < y.hi; });
  std::vector<edge_faces> edges;
  for (std::size_t i = 0; i + 1 < hs.size(); ++i)
    if (hs[i].lo == hs[i + 1].lo && hs[i].hi == hs[i + 1].hi) {
      edges.push_back({hs[i].lo, hs[i].hi, hs[i].face, hs[i + 1].face});
      ++i;
    }
  return edges;
}


namespace detail::silhouette {

/// True when the (2r + 1)^2 pixels around q's pixel, r = ceil(band), hold both mask and background:
/// q lies within about `band` pixels of the mask's outline.
[[nodiscard]] inline bool near_outline(const gray_image& mask, const Vec2<double>& q, double band) {
  const auto r = static_cast<index_t>(std::ceil(band));
  const auto x = static_cast<index_t>(std::lround(q.x())), y = static_cast<index_t>(std::lround(q.y()));
  bool in = false, out = false;
  for (index_t yy = y - r; yy <= y + r; ++yy)
    for (index_t xx = x - r; xx <= x + r; ++xx) {
      const bool m = mask.contains(xx, yy) && mask(xx, yy) != 0;
      in = in || m;
      out = out || !m;
    }
  return in && out;
}

}  // namespace detail::silhouette

/// What the outline selection needs of one view: every vertex's pixel (NaN behind the camera),
/// which faces are turned towards the camera, and the rendered mask.
struct view_projection {
  std::vector<Vec2<double>> pixel;
  std::vector<std::uint8_t> front;
  gray_image mask;
};

/// Projects a closed mesh into `cam` and renders its mask from the front faces only: for a closed
/// mesh every ray that meets the surface enters it through a front face, so their union is the
/// silhouette, without a depth test and with half the triangles.
/// One outline observation: vertex `vertex` of frame `frame` seen in view `view`, and the model's
/// own signed distance at it when it was selected (the offset the observed field must match).
struct outline_point {
  index_t frame, view, vertex;
  double model_sdf;
  friend bool operator==(const outline_point&, const outline_point&) = default;
};

namespace detail::silhouette {

template <class C>
void project_view(const C& cam, const RowsX3<double>& vertices, const face_list& faces, view_projection& out) {
  const index_t V = vertices.rows(), F = faces.rows();
  const Mat34<double> P = cam.projection().template cast<double>();
  out.pixel.resize(static_cast<std::size_t>(V));
  for (index_t v = 0; v < V; ++v) {
    const Vec3<double> X = vertices.row(v).transpose();
    out.pixel[static_cast<std::size_t>(v)] =
        P.row(2).head<3>().dot(X) + P(2, 3) > 0
            ? Vec2<double>(cam.project(X.template cast<typename C::scalar_type>()).template cast<double>())
            : Vec2<double>::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  const Vec3<double> centre = cam.position().template cast<double>();
  out.front.resize(static_cast<std::size_t>(F));
  out.mask = gray_image(static_cast<index_t>(cam.image_size().x()), static_cast<index_t>(cam.image_size().y()));
  for (index_t f = 0; f < F; ++f) {
    const Vec3<double> a = vertices.row(faces(f, 0)).transpose(), b = vertices.row(faces(f, 1)).transpose(),
                       c = vertices.row(faces(f, 2)).transpose();
    const bool front = (b - a).cross(c - a).dot(centre - a) > 0;
    out.front[static_cast<std::size_t>(f)] = front;
    if (front)
      render::for_each_covered_pixel(out.pixel[static_cast<std::size_t>(faces(f, 0))], out.pixel[static_cast<std::size_t>(faces(f, 1))],
                                     out.pixel[static_cast<std::size_t>(faces(f, 2))], out.mask.width(), out.mask.height(),
                                     [&](index_t x, index_t y, double, double, double) { out.mask(x, y) = 255; });
  }
}


}  // namespace detail::silhouette

/// Appends to `points` the outline vertices (see the file comment) of the mesh `vertices` in
/// `cam`, tagged with `frame` and `view`; `proj` is left holding the projection and the rendered
/// mask, `mark` is scratch (one byte per vertex).
template <class C>
void select_outline(const C& cam, const RowsX3<double>& vertices, const face_list& faces, const std::vector<edge_faces>& edges,
                    double band, index_t frame, index_t view, view_projection& proj, std::vector<std::uint8_t>& mark,
                    std::vector<outline_point>& points) {
  detail::silhouette::project_view(cam, vertices, faces, proj);
  const gray_image& rendered = proj.mask;
  std::optional<render::float_image> rendered_sdf;  // only when a local sample is not exact
  mark.assign(static_cast<std::size_t>(vertices.rows()), std::uint8_t{0});
  for (const auto& e : edges)
    if (proj.front[static_cast<std::size_t>(e.f0)] != proj.front[static_cast<std::size_t>(e.f1)])
      mark[static_cast<std::size_t>(e.a)] = mark[static_cast<std::size_t>(e.b)] = 1;
  for (index_t v = 0; v < vertices.rows(); ++v) {
    if (!mark[static_cast<std::size_t>(v)]) continue;
    const Vec2<double>& q = proj.pixel[static_cast<std::size_t>(v)];
    if (!q.allFinite() || q.x() < 0 || q.y() < 0 || q.x() > double(rendered.width() - 1) || q.y() > double(rendered.height() - 1))
      continue;
    if (!detail::silhouette::near_outline(rendered, q, band)) continue;
    // The rendered mask's own signed distance at the vertex: the outline is within the band, so a
    // window a few pixels wide gives the transform's exact value.
    double model_sdf = render::sample_signed_distance_near(rendered, q.x(), q.y(), static_cast<index_t>(std::ceil(band)) + 3);
    if (!std::isfinite(model_sdf)) {
      if (!rendered_sdf) rendered_sdf = render::signed_distance(rendered);
      model_sdf = rendered_sdf->sample(q.x(), q.y());
    }
    points.push_back({frame, view, v, model_sdf});
  }
}

/// Renders a closed mesh (vertices V x 3, the model's faces) as a binary mask in `cam`'s image.
template <class C>
[[nodiscard]] gray_image render_mask(const C& cam, const RowsX3<double>& vertices, const face_list& faces) {
  view_projection p;
  detail::silhouette::project_view(cam, vertices, faces, p);
  return std::move(p.mask);
}

/// One view of a silhouette: its camera and the observed mask's signed distance (pixels, negative
/// inside: render::signed_distance).
template <class C>
struct outline_view {
  const C* camera = nullptr;
  const render::float_image* sdf = nullptr;
};

/// The outline distances e_i = sdf(pi(v_i)) - c_i of the mesh `vertices` at `points` (each point's
/// `view` indexes `views`; its frame is not used), in `points`' order (pixels; the field is
/// clamped at its border, so a point off the view's image reads the border's distance). A point
/// behind its camera gets the view's largest distance (its width or height).
template <class C>
void outline_distances(const std::vector<outline_point>& points, const RowsX3<double>& vertices,
                       std::span<const outline_view<C>> views, std::vector<double>& e) {
  e.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    const auto& v = views[static_cast<std::size_t>(p.view)];
    const Vec3<double> X = vertices.row(p.vertex).transpose();
    const Vec2<double> q = v.camera->project(X.template cast<typename C::scalar_type>()).template cast<double>();
    e[i] = q.allFinite() ? v.sdf->sample(q.x(), q.y()) - p.model_sdf : std::numeric_limits<double>::quiet_NaN();
    if (!std::isfinite(e[i])) e[i] = static_cast<double>(std::max(v.sdf->width(), v.sdf->height()));
  }
}

/// Scratch of mean_outline_cost, reused across calls.
struct outline_cost_workspace {
  std::vector<double> distances, view;
};

/// The mean robust outline distance of the mesh `vertices` over `points`: the mean of
/// rho(e_i^2) (body/fit.hpp's robust loss at `scale_px` pixels) of outline_distances. With
/// `centre_views`, each view's distances are taken relative to their median: a view's common
/// offset (a body a little too wide, a mask a little dilated by its segmentation) moves the whole
/// outline out or in, which a pose direction would otherwise absorb. NaN when `points` is empty.
template <class C>
[[nodiscard]] double mean_outline_cost(const std::vector<outline_point>& points, const RowsX3<double>& vertices,
                                       std::span<const outline_view<C>> views, robust_loss loss, double scale_px, bool centre_views,
                                       outline_cost_workspace& ws) {
  if (points.empty()) return std::numeric_limits<double>::quiet_NaN();
  auto& e = ws.distances;
  outline_distances(points, vertices, views, e);
  if (centre_views)
    for (std::size_t v = 0; v < views.size(); ++v) {
      ws.view.clear();
      for (std::size_t i = 0; i < points.size(); ++i)
        if (points[i].view == static_cast<index_t>(v)) ws.view.push_back(e[i]);
      if (ws.view.empty()) continue;
      const auto mid = ws.view.begin() + static_cast<std::ptrdiff_t>(ws.view.size() / 2);
      std::nth_element(ws.view.begin(), mid, ws.view.end());
      const double median = *mid;
      for (std::size_t i = 0; i < points.size(); ++i)
        if (points[i].view == static_cast<index_t>(v)) e[i] -= median;
    }
  double sum = 0;
  for (const double x : e) sum += evaluate_loss(loss, x * x, scale_px).rho;
  return sum / static_cast<double>(e.size());
}

}  // namespace mbk::body
