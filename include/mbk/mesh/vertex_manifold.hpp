#pragma once
// Vertex manifoldness, the half of "2-manifold" that mesh/topology.hpp's edge checks leave out:
// the faces around every vertex must form one fan closed into a single cycle. Two cones touching
// at their apex ("bow tie"), or a vertex where two sheets meet, have edge-manifold edges but a
// non-manifold vertex. Orientation-independent (link edges are taken undirected), so that it
// reports apart from check_closed_manifold's orientation test.

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include "mbk/core/eigen_types.hpp"
#include "mbk/core/error.hpp"
#include "mbk/mesh/concepts.hpp"

namespace mbk::mesh {

/// Number of vertices used by `faces` whose fan of faces is not a single closed cycle (a
/// boundary vertex of an open mesh counts as non-manifold here). 0 for a closed 2-manifold.
template <TriangleRange Faces>
[[nodiscard]] index_t count_non_manifold_vertices(const Faces& faces, index_t vertex_count) {
  // The link of vertex a in face (a, b, c) is the edge b - c.
  std::vector<std::vector<std::pair<index_t, index_t>>> link(static_cast<std::size_t>(vertex_count));
  const index_t nf = count_of(faces);
  for (index_t f = 0; f < nf; ++f) {
    const auto t = triangle_at(faces, f);
    for (int i = 0; i < 3; ++i) {
      MBK_EXPECTS(t[static_cast<std::size_t>(i)] >= 0 && t[static_cast<std::size_t>(i)] < vertex_count, "face vertex",
                  t[static_cast<std::size_t>(i)], "expected an index < vertex_count");
      link[static_cast<std::size_t>(t[static_cast<std::size_t>(i)])].emplace_back(t[static_cast<std::size_t>((i + 1) % 3)],
                                                                                   t[static_cast<std::size_t>((i + 2) % 3)]);
    }
  }
  index_t bad = 0;
  std::vector<index_t> ends;
  std::vector<char> seen;
  for (const auto& L : link) {
    if (L.empty()) continue;
    // Every link vertex must have degree 2 ...
    ends.clear();
    for (const auto& [b, c] : L) {
      ends.push_back(b);
      ends.push_back(c);
    }
    std::sort(ends.begin(), ends.end());
    bool ok = L.size() >= 3;
    for (std::size_t i = 0; ok && i < ends.size(); i += 2)
      ok = ends[i] == ends[i + 1] && (i + 2 >= ends.size() || ends[i + 2] != ends[i]);
    // ... and one walk from the first edge must visit all link edges.
    if (ok) {
      seen.assign(L.size(), 0);
      seen[0] = 1;
      std::size_t steps = 1;
      index_t at = L[0].second;
      for (bool moved = true; moved;) {
        moved = false;
        for (std::size_t j = 0; j < L.size(); ++j)
          if (!seen[j] && (L[j].first == at || L[j].second == at)) {
            seen[j] = 1;
            at = L[j].first == at ? L[j].second : L[j].first;
            ++steps;
            moved = true;
            break;
          }
      }
      ok = steps == L.size() && at == L[0].first;
    }
    if (!ok) ++bad;
  }
  return bad;
}

}  // namespace mbk::mesh
