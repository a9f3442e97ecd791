#!/usr/bin/python3
"""Volume and the 14 circumferences of a body mesh: NumPy / SciPy versus mbk, in one run.

The mesh is mbk's procedural body (written by `bench_anthropometry --peer`, with the planes mbk
used and its results). The peer is the vectorised NumPy way a trimesh-style library does it:
  - volume: the divergence theorem over all faces at once (sum of det[v0 v1 v2] / 6);
  - each circumference: signed distances of all vertices to the plane, the faces the plane
    crosses, one segment per crossed face (its points on the crossed edges), loops as the
    connected components of the segments (points shared through mesh edges;
    scipy.sparse.csgraph), the loop whose convex hull in the plane holds the plane's point (the
    smallest such), and the perimeter of that hull (scipy.spatial.ConvexHull in 2D: `area` is
    the perimeter).
mbk's side is `measure()` without segment cuts (volume, circumferences, lengths, weight: it does
more than the peer), and with them. Both best-of-N on one thread; results compared to 1e-9.

    /usr/bin/python3 bench/peers/anthropometry.py [path/to/bench_anthropometry] [level] [repeats]

Default binary: build/bench/bench/bench_anthropometry (preset `bench`); level 2 (8.6k vertices)
or 3 (34k).
"""
import os

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[var] = "1"

import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from scipy.sparse import coo_matrix  # noqa: E402
from scipy.sparse.csgraph import connected_components  # noqa: E402
from scipy.spatial import ConvexHull  # noqa: E402


def volume(v, f):
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    return np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0


def plane_basis(n):
    t = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(n, t)
    u /= np.linalg.norm(u)
    return u, np.cross(n, u)


def circumference(v, f, point, normal, edge_index):
    d = (v - point) @ normal
    above = d >= 0
    fa = above[f]
    crossed = np.nonzero(fa.any(axis=1) & ~fa.all(axis=1))[0]
    if crossed.size == 0:
        return np.nan
    # The two crossed edges of each face, as (i, j) vertex pairs; the point on edge (i, j).
    tri = f[crossed]
    pairs = np.stack([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]], axis=1)  # faces x 3 x 2
    cut = above[pairs[..., 0]] != above[pairs[..., 1]]  # faces x 3, two True per face
    e = pairs[cut].reshape(-1, 2, 2)  # faces x 2 edges x 2 vertices
    i, j = e[..., 0], e[..., 1]
    t = d[i] / (d[i] - d[j])
    p = v[i] + t[..., None] * (v[j] - v[i])  # faces x 2 x 3
    # Points are shared by the two faces of an edge: label them by their edge, then connect.
    keys = edge_index(np.minimum(i, j), np.maximum(i, j))
    uniq, inv = np.unique(keys.ravel(), return_inverse=True)
    inv = inv.reshape(-1, 2)
    n_points = uniq.size
    g = coo_matrix((np.ones(len(inv)), (inv[:, 0], inv[:, 1])), shape=(n_points, n_points))
    _, label = connected_components(g, directed=False)
    pts = np.empty((n_points, 3))
    pts[inv.ravel()] = p.reshape(-1, 3)
    u, w = plane_basis(normal)
    q = np.stack([(pts - point) @ u, (pts - point) @ w], axis=1)
    best, best_area = np.nan, np.inf
    for lab in np.unique(label):
        loop = q[label == lab]
        if len(loop) < 3:
            continue
        hull = ConvexHull(loop)
        if np.all(hull.equations[:, 2] <= 0) and hull.volume < best_area:  # holds the point (origin)
            best, best_area = hull.area, hull.volume
    return best


def measure(v, f, points, normals):
    nv = len(v)

    def edge_index(lo, hi):
        return lo.astype(np.int64) * nv + hi

    vol = volume(v, f)
    tapes = np.array([circumference(v, f, points[k], normals[k], edge_index) for k in range(len(points))])
    return vol, tapes


def best(repeats, fn):
    t, out = float("inf"), None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        t = min(t, time.perf_counter() - t0)
    return t, out


def main():
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    binary = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "build", "bench", "bench", "bench_anthropometry")
    level = int(sys.argv[2]) if len(sys.argv) > 2 else 2
    repeats = int(sys.argv[3]) if len(sys.argv) > 3 else 20
    with tempfile.TemporaryDirectory() as tmp:
        out = subprocess.run([binary, "--peer", tmp, str(level), str(repeats)], check=True, capture_output=True,
                             text=True).stdout
        times = dict(line.split() for line in out.strip().splitlines())
        load = {n: np.load(os.path.join(tmp, n + ".npy")).squeeze() for n in
                ("vertices", "faces", "circ_points", "circ_normals", "circ_tape", "volume")}
    v, f = load["vertices"], load["faces"].astype(np.int64)
    t_np, (vol, tapes) = best(repeats, lambda: measure(v, f, load["circ_points"], load["circ_normals"]))
    err_vol = abs(vol - float(load["volume"])) / vol
    err_tape = np.nanmax(np.abs(tapes - load["circ_tape"]) / load["circ_tape"])
    t_without = float(times["mbk_without_segments_seconds"])
    t_all = float(times["mbk_all_seconds"])
    print(f"procedural body, level {level}: {len(v)} vertices, {len(f)} faces; best of {repeats}, one thread")
    print(f"{'':44}{'time':>10}{'numpy/mbk':>12}")
    print(f"{'numpy/scipy: volume + 14 circumferences':44}{t_np * 1e3:8.3f}ms")
    print(f"{'mbk measure(): + 5 lengths, weight':44}{t_without * 1e3:8.3f}ms{t_np / t_without:11.1f}x")
    print(f"{'mbk measure(): + 14 cuts, 15 segment masses':44}{t_all * 1e3:8.3f}ms{t_np / t_all:11.1f}x")
    print(f"volume rel. diff {err_vol:.2e}; circumference max rel. diff {err_tape:.2e}")
    ok = err_vol <= 1e-12 and err_tape <= 1e-9 and not np.isnan(tapes).any()
    print("equal (volume 1e-12, circumferences 1e-9):", "yes" if ok else "NO")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
