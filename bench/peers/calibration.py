#!/usr/bin/python3
"""mbk's calibration side by side with its peers, in one run (CPU time of each side).

1. Checkerboard detection + intrinsic calibration on OpenCV's sample images
   (../shared/data/opencv-chessboard/left*.jpg, 9x6 inner corners, 25 mm): python3-opencv's
   cv2.findChessboardCorners + cv2.cornerSubPix per image and cv2.calibrateCamera, against
   `bench_calibration --peer-chessboard DIR REPEATS` (mbk::opencv::detect_chessboard +
   calibrate_intrinsics on the same images, CPU seconds measured in-process). Both sides also
   print the calibration they found.
2. Bundle adjustment per 1,000 observations: scipy.optimize.least_squares with a sparse Jacobian
   pattern, method 'trf' and a Huber loss (what anipose's bundle adjustment runs), on a scene built
   the same way as bench_calibration's BM_BundleAdjustEigen / BM_BundleAdjustCeres (4 cameras on
   a 4 m circle, points in a 1 x 1 x 1.8 m box, 0.5 px noise, 5 % outliers, cameras but the first
   and the points perturbed; the same construction, not the same random numbers), against those
   benchmarks' CPU time.
3. ChArUco detection + intrinsic calibration on 12 rendered views of a 7x5 board (40 mm squares,
   30 mm markers, DICT_4X4_50; every other view partly covered), written by
   `bench_calibration --render-charuco DIR` (../shared/data has no ChArUco photographs): cv2.aruco's
   pre-4.7 API as a cv2 user calls it (detectMarkers, refineDetectedMarkers,
   interpolateCornersCharuco with minMarkers 2, then cv2.aruco.calibrateCameraCharuco), against
   `bench_calibration --peer-charuco DIR REPEATS` (mbk::opencv::detect_charuco, the same calls
   plus a second cornerSubPix pass with a window kept inside the corner-marker gap, then
   calibrate_intrinsics). Needs python3-opencv's cv2.aruco (Debian 12: OpenCV 4.6).

Usage (Debian's python3 with numpy, scipy, python3-opencv):
  /usr/bin/python3 bench/peers/calibration.py --bench build/bench/bench/bench_calibration \
      [--data ../shared/data] [--repeat 3] [--parts 1,2,3]
"""

import argparse
import glob
import math
import os
import subprocess
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from timing import best_cpu, google_benchmark  # noqa: E402  (bench/peers/timing.py)


# ---------------------------------------------------------------------------------------------
# 1. Checkerboard detection + calibration
# ---------------------------------------------------------------------------------------------
def chessboard(args):
    import cv2
    folder = os.path.join(args.data, 'opencv-chessboard')
    paths = sorted(glob.glob(os.path.join(folder, 'left*.jpg')))
    images = [cv2.imread(p, cv2.IMREAD_GRAYSCALE) for p in paths]
    pattern = (9, 6)
    board = np.zeros((9 * 6, 3), np.float32)
    board[:, :2] = np.mgrid[0:9, 0:6].T.reshape(-1, 2) * 0.025
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 30, 1e-3)

    def detect():
        found = []
        for img in images:
            ok, corners = cv2.findChessboardCorners(img, pattern, flags=cv2.CALIB_CB_ADAPTIVE_THRESH + cv2.CALIB_CB_NORMALIZE_IMAGE)
            if ok:
                found.append(cv2.cornerSubPix(img, corners, (11, 11), (-1, -1), criteria))
        return found

    t_detect, corners = best_cpu(args.repeat, detect)
    size = images[0].shape[::-1]
    t_calib, cal = best_cpu(args.repeat, lambda: cv2.calibrateCamera([board] * len(corners), corners, size, None, None))
    rms, K = cal[0], cal[1]
    m = peer_run(args, '--peer-chessboard', folder)
    n = len(images)
    print(f'1. Checkerboard detection + calibration, {n} images of {size[0]}x{size[1]} (opencv-chessboard/left*.jpg)')
    print(f'   cv2 detect (findChessboardCorners + cornerSubPix): {t_detect / n * 1e3:8.2f} ms/image')
    print(f'   mbk detect_chessboard                            : {m["detect_seconds"] / m["images"] * 1e3:8.2f} ms/image'
          f'   ratio {t_detect / m["detect_seconds"]:.2f} x')
    print(f'   cv2.calibrateCamera ({len(corners)} views)                 : {t_calib / len(corners) * 1e3:8.2f} ms/view'
          f'   fx {K[0, 0]:.2f} cx {K[0, 2]:.2f} cy {K[1, 2]:.2f} rms {rms:.3f}')
    print(f'   mbk calibrate_intrinsics ({int(m["views"])} views)            : {m["calibrate_seconds"] / m["views"] * 1e3:8.2f} ms/view'
          f'   fx {m["fx"]:.2f} cx {m["cx"]:.2f} cy {m["cy"]:.2f} rms {m["rms"]:.3f}'
          f'   ratio {t_calib / m["calibrate_seconds"]:.2f} x')
    print_totals(t_detect + t_calib, m, n)


def peer_run(args, mode, folder):
    """The "key value" lines of `bench_calibration MODE FOLDER REPEATS`."""
    out = subprocess.run([args.bench, mode, folder, str(args.repeat)], check=True, capture_output=True, text=True).stdout
    return {k: float(v) for k, v in (line.split() for line in out.strip().splitlines())}


def print_totals(total_cv, m, n):
    total_mbk = m['detect_seconds'] + m['calibrate_seconds']
    print(f'   detection + calibration per image: cv2 {total_cv / n * 1e3:.2f} ms, mbk {total_mbk / n * 1e3:.2f} ms,'
          f' ratio {total_cv / total_mbk:.2f} x')


# ---------------------------------------------------------------------------------------------
# 3. ChArUco detection + calibration
# ---------------------------------------------------------------------------------------------
def charuco(args):
    import cv2
    aruco = cv2.aruco
    with tempfile.TemporaryDirectory() as folder:
        subprocess.run([args.bench, '--render-charuco', folder], check=True)
        paths = sorted(glob.glob(os.path.join(folder, 'view*.png')))
        images = [cv2.imread(p, cv2.IMREAD_GRAYSCALE) for p in paths]
        m = peer_run(args, '--peer-charuco', folder)
    dictionary = aruco.getPredefinedDictionary(aruco.DICT_4X4_50)
    board = aruco.CharucoBoard_create(7, 5, 0.04, 0.03, dictionary)
    params = aruco.DetectorParameters_create()

    def detect():
        found_corners, found_ids = [], []
        for img in images:
            corners, ids, rejected = aruco.detectMarkers(img, dictionary, parameters=params)
            if ids is None:
                continue
            corners, ids, rejected, _ = aruco.refineDetectedMarkers(img, board, corners, ids, rejected)
            count, cc, ci = aruco.interpolateCornersCharuco(corners, ids, img, board, minMarkers=2)
            if count >= 6:
                found_corners.append(cc)
                found_ids.append(ci)
        return found_corners, found_ids

    t_detect, (corners, ids) = best_cpu(args.repeat, detect)
    size = images[0].shape[::-1]
    t_calib, cal = best_cpu(args.repeat, lambda: aruco.calibrateCameraCharuco(corners, ids, board, size, None, None))
    rms, K = cal[0], cal[1]
    n = len(images)
    print(f'3. ChArUco detection + calibration, {n} rendered images of {size[0]}x{size[1]} (7x5 squares, 6 partly covered)')
    print(f'   cv2.aruco detect (markers, refine, interpolate)  : {t_detect / n * 1e3:8.2f} ms/image')
    print(f'   mbk detect_charuco                               : {m["detect_seconds"] / m["images"] * 1e3:8.2f} ms/image'
          f'   ratio {t_detect / m["detect_seconds"]:.2f} x')
    print(f'   cv2.aruco.calibrateCameraCharuco ({len(corners)} views)     : {t_calib / len(corners) * 1e3:8.2f} ms/view'
          f'   fx {K[0, 0]:.2f} cx {K[0, 2]:.2f} cy {K[1, 2]:.2f} rms {rms:.3f}')
    print(f'   mbk calibrate_intrinsics ({int(m["views"])} views)            : {m["calibrate_seconds"] / m["views"] * 1e3:8.2f} ms/view'
          f'   fx {m["fx"]:.2f} cx {m["cx"]:.2f} cy {m["cy"]:.2f} rms {m["rms"]:.3f}'
          f'   ratio {t_calib / m["calibrate_seconds"]:.2f} x')
    print_totals(t_detect + t_calib, m, n)


# ---------------------------------------------------------------------------------------------
# 2. Bundle adjustment (scipy, as anipose)
# ---------------------------------------------------------------------------------------------
def rodrigues(r):
    th = np.linalg.norm(r)
    if th < 1e-12:
        return np.eye(3)
    k = r / th
    Kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(th) * Kx + (1 - math.cos(th)) * Kx @ Kx


def project(rvecs, tvecs, X, cam, f, c, k1, k2):
    """Pixels of points X[i] in cameras cam[i] (vectorised Rodrigues + k1 k2 distortion)."""
    th = np.linalg.norm(rvecs, axis=1)[:, None]
    with np.errstate(invalid='ignore', divide='ignore'):
        k = np.where(th > 1e-12, rvecs / th, 0.0)
    cos, sin = np.cos(th), np.sin(th)
    Xc = X * cos + np.cross(k, X) * sin + k * np.sum(k * X, axis=1)[:, None] * (1 - cos) + tvecs
    xn = Xc[:, :2] / Xc[:, 2:3]
    r2 = np.sum(xn ** 2, axis=1)[:, None]
    return f * xn * (1 + k1 * r2 + k2 * r2 * r2) + c


def ba_scene(n_obs, seed=5):
    rng = np.random.default_rng(seed)
    n_points = n_obs // 4
    rv, tv = [], []
    for j in range(4):
        a = 2 * math.pi * j / 4 + 0.3
        C = np.array([4 * math.cos(a), 4 * math.sin(a), 1.5])
        z = -C / np.linalg.norm(C)
        x = np.cross([0, 0, 1.0], z)
        x /= np.linalg.norm(x)
        y = np.cross(z, x)
        R = np.vstack([x, y, z])
        th = math.acos(max(-1, min(1, (np.trace(R) - 1) / 2)))
        w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / (2 * math.sin(th))
        rv.append(w * th)
        tv.append(-R @ C)
    rv, tv = np.array(rv), np.array(tv)
    X = np.c_[rng.uniform(-0.5, 0.5, n_points), rng.uniform(-0.5, 0.5, n_points), rng.uniform(0, 1.8, n_points)]
    cam = np.repeat(np.arange(4), n_points)
    pt = np.tile(np.arange(n_points), 4)
    q = project(rv[cam], tv[cam], X[pt], cam, 1400.0, np.array([960.0, 540.0]), -0.05, 0.01)
    q += rng.normal(0, 0.5, q.shape)
    bad = rng.uniform(size=len(q)) < 0.05
    q[bad] += rng.uniform(-50, 50, (bad.sum(), 2))
    rv0, tv0 = rv.copy(), tv.copy()
    for j in range(1, 4):
        rv0[j] = cv2_rodrigues_compose(rng.uniform(-0.03, 0.03, 3), rv[j])
        tv0[j] = tv[j] + np.array([0.03, -0.02, 0.02])
    X0 = X + np.c_[rng.uniform(-0.03, 0.03, (n_points, 2)), np.full(n_points, 0.02)]
    return rv0, tv0, X0, cam, pt, q


def cv2_rodrigues_compose(d, r):
    """Rotation vector of exp([d]x) exp([r]x)."""
    R = rodrigues(d) @ rodrigues(r)
    th = math.acos(max(-1, min(1, (np.trace(R) - 1) / 2)))
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]]) / (2 * math.sin(th))
    return w * th


def scipy_ba(n_obs):
    from scipy.optimize import least_squares
    from scipy.sparse import lil_matrix
    rv0, tv0, X0, cam, pt, q = ba_scene(n_obs)
    n_points = X0.shape[0]
    ncam = 3  # camera 0 held (the gauge, as in mbk)

    def unpack(x):
        rv = np.vstack([rv0[:1], x[:3 * ncam].reshape(ncam, 3)])
        tv = np.vstack([tv0[:1], x[3 * ncam:6 * ncam].reshape(ncam, 3)])
        return rv, tv, x[6 * ncam:].reshape(n_points, 3)

    def residuals(x):
        rv, tv, X = unpack(x)
        return (project(rv[cam], tv[cam], X[pt], cam, 1400.0, np.array([960.0, 540.0]), -0.05, 0.01) - q).ravel()

    A = lil_matrix((2 * len(q), 6 * ncam + 3 * n_points), dtype=int)
    rows = np.arange(len(q))
    for s in range(3):
        moving = cam > 0
        for k in (0, 1):
            A[2 * rows[moving] + k, 3 * (cam[moving] - 1) + s] = 1
            A[2 * rows[moving] + k, 3 * ncam + 3 * (cam[moving] - 1) + s] = 1
            A[2 * rows + k, 6 * ncam + 3 * pt + s] = 1
    x0 = np.concatenate([rv0[1:].ravel(), tv0[1:].ravel(), X0.ravel()])
    return lambda: least_squares(residuals, x0, jac_sparsity=A, method='trf', loss='huber', f_scale=4.0, x_scale='jac',
                                 ftol=1e-10, xtol=1e-10, gtol=1e-10, max_nfev=1000)


def bundle_adjustment(args):
    res = google_benchmark(args.bench, 'BM_BundleAdjust')
    print('2. Bundle adjustment, 4 cameras, extrinsics + points, Huber 4 px (CPU ms per 1,000 observations)')
    for n in (1000, 10000):
        t_scipy, sol = best_cpu(max(1, args.repeat // 2), scipy_ba(n))
        line = f'   {n:6d} observations: scipy least_squares (trf, sparse) {t_scipy / n * 1e6:9.2f} ms ({sol.nfev} evaluations)'
        for solver in ('Eigen', 'Ceres'):
            key = f'BM_BundleAdjust{solver}/{n}/0'
            if key in res:
                t, b = res[key]
                line += f' | mbk {solver} {t / n * 1e6:7.2f} ms ({int(b.get("lm_iterations", 0))} it), ratio {t_scipy / t:6.1f} x'
        print(line)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--bench', required=True, help='bench_calibration executable')
    ap.add_argument('--data', default=os.path.join(os.path.dirname(__file__), '../../../shared/data'))
    ap.add_argument('--repeat', type=int, default=3)
    ap.add_argument('--parts', default='1,2,3')
    args = ap.parse_args()
    parts = set(args.parts.split(','))
    print(f'load average {os.getloadavg()[0]:.1f}; times are CPU seconds')
    if '1' in parts:
        chessboard(args)
    if '2' in parts:
        bundle_adjustment(args)
    if '3' in parts:
        charuco(args)


if __name__ == '__main__':
    main()
