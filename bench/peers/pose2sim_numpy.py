"""Pose2Sim's robust triangulation, written the way Pose2Sim writes it (NumPy, one point at a time).

This is the peer of mbk's triangulation (bench/peers/triangulation.py imports it) and the
executable statement of the algorithm mbk reproduces. The structure follows Pose2Sim's
`triangulation.py` / `common.py` (v0.6 to v0.9): per frame and keypoint, observations with a
likelihood below the threshold become NaN; then for nb_cams_off = 0, 1, 2, ... every combination
of nb_cams_off cameras (over *all* cameras, including the ones already NaN) is blanked, each
remaining set is triangulated by the weighted DLT (A built with np.vstack, np.linalg.svd), its
mean reprojection error computed with the undistorted projection matrices, and the combination
with the smallest error kept (np.nanargmin: first one on ties); the loop stops when that error is
<= the threshold, or before a level whose most-excluded combination would leave fewer than
min_cameras cameras. A point whose best error is still over the threshold is missing (NaN).
Then every coordinate column is gap-filled with scipy's interp1d (gaps <= N frames, extrapolating
at the ends), and Z-up becomes Y-up: new (X, Y, Z) = old (Y, Z, X).

Written for this project from the published algorithm; no Pose2Sim code is copied.
Run with Debian's /usr/bin/python3 (numpy, scipy; no OpenCV needed here).
"""

import itertools as it
import json
import math
import os
import re
import tomllib

import numpy as np
from scipy import interpolate


# ---------------------------------------------------------------------------------------------
# Inputs
# ---------------------------------------------------------------------------------------------
def rodrigues(r):
    """Rotation matrix of a rotation vector (as cv2.Rodrigues)."""
    r = np.asarray(r, dtype=float)
    theta = np.linalg.norm(r)
    if theta < 1e-300:
        return np.eye(3)
    k = r / theta
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(theta) * K + (1 - math.cos(theta)) * (K @ K)


def read_projections(calib_file):
    """P = K [R | t] of every camera of a Pose2Sim calibration TOML, in file order."""
    with open(calib_file, 'rb') as f:
        calib = tomllib.load(f)
    P = []
    for cam, c in calib.items():
        if cam == 'metadata':
            continue
        K = np.array(c['matrix'], dtype=float)
        Kh = np.block([K, np.zeros((3, 1))])
        R = rodrigues(c['rotation'])
        T = np.array(c['translation'], dtype=float)
        H = np.block([[R, T.reshape(3, 1)], [np.zeros(3), 1]])
        P.append(Kh @ H)
    return P


def last_number(s):
    numbers = re.findall(r'\d+', s)
    return (False, int(numbers[-1])) if numbers else (True, s)


def read_pose_folder(pose_dir, keypoint_ids):
    """x, y, likelihood arrays of shape (frames, cams, keypoints); NaN where not detected."""
    cam_dirs = sorted([d for d in os.listdir(pose_dir) if 'json' in d and os.path.isdir(os.path.join(pose_dir, d))],
                      key=last_number)
    files = [sorted([f for f in os.listdir(os.path.join(pose_dir, d)) if f.endswith('.json')], key=last_number)
             for d in cam_dirs]
    n_frames = max(len(f) for f in files)
    xyl = np.full((3, n_frames, len(cam_dirs), len(keypoint_ids)), np.nan)
    for c, d in enumerate(cam_dirs):
        for fname in files[c]:
            f = int(re.split(r'(\d+)', fname)[-2])
            if f >= n_frames:
                continue
            with open(os.path.join(pose_dir, d, fname)) as fh:
                js = json.load(fh)
            try:
                kp = js['people'][0]['pose_keypoints_2d']
            except (KeyError, IndexError):
                continue
            for k, kid in enumerate(keypoint_ids):
                if 3 * kid + 2 < len(kp):
                    xyl[:, f, c, k] = kp[3 * kid:3 * kid + 3]
    return xyl[0], xyl[1], xyl[2]


# ---------------------------------------------------------------------------------------------
# The per-point kernels, as Pose2Sim writes them
# ---------------------------------------------------------------------------------------------
def weighted_triangulation(P_all, x_all, y_all, likelihood_all):
    A = np.empty((0, 4))
    for c in range(len(x_all)):
        P_cam = P_all[c]
        A = np.vstack((A, (P_cam[0] - x_all[c] * P_cam[2]) * likelihood_all[c]))
        A = np.vstack((A, (P_cam[1] - y_all[c] * P_cam[2]) * likelihood_all[c]))
    if np.shape(A)[0] >= 4:
        _, _, Vt = np.linalg.svd(A)
        V = Vt.T
        Q = np.array([V[0][3] / V[3][3], V[1][3] / V[3][3], V[2][3] / V[3][3], 1])
    else:
        Q = np.array([np.nan, np.nan, np.nan, 1])
    return Q


def reprojection(P_all, Q):
    x_calc, y_calc = [], []
    for P_cam in P_all:
        x_calc.append(P_cam[0] @ Q / (P_cam[2] @ Q))
        y_calc.append(P_cam[1] @ Q / (P_cam[2] @ Q))
    return x_calc, y_calc


def euclidean_distance(q1, q2):
    dist = np.array(q2) - np.array(q1)
    if np.isnan(dist).all():
        dist = np.full_like(dist, np.inf)
    return np.sqrt(np.nansum([d ** 2 for d in dist]))


def triangulation_from_best_cameras(x_files, y_files, likelihood_files, P, error_threshold, min_cameras):
    """One keypoint in one frame: (Q[3], error, nb_cams_excluded, id_excluded_cams)."""
    n_cams = len(x_files)
    error_min = np.inf
    nb_cams_off = 0
    best_cams = None
    Q = np.array([np.nan, np.nan, np.nan])
    nb_cams_excluded = n_cams
    id_cams_off_tot = None
    while error_min > error_threshold and n_cams - nb_cams_off >= min_cameras:
        id_cams_off = np.array(list(it.combinations(range(n_cams), nb_cams_off)))
        x_filt = np.vstack([x_files.copy()] * len(id_cams_off))
        y_filt = np.vstack([y_files.copy()] * len(id_cams_off))
        l_filt = np.vstack([likelihood_files.copy()] * len(id_cams_off))
        if nb_cams_off > 0:
            for i in range(len(id_cams_off)):
                x_filt[i][id_cams_off[i]] = np.nan
                y_filt[i][id_cams_off[i]] = np.nan
                l_filt[i][id_cams_off[i]] = np.nan
        id_cams_off_tot_new = [np.argwhere(np.isnan(x)).ravel() for x in l_filt]
        nb_cams_excluded_filt = [np.count_nonzero(np.nan_to_num(x) == 0) for x in l_filt]
        if max(nb_cams_excluded_filt) > n_cams - min_cameras:
            break
        id_cams_off_tot = id_cams_off_tot_new
        keep = [[i for i in range(n_cams) if not np.isnan(l_filt[j][i]) and not l_filt[j][i] == 0.]
                for j in range(len(id_cams_off))]
        P_filt = [[P[i] for i in k] for k in keep]
        x_f = [np.array([x_filt[j][i] for i in k]) for j, k in enumerate(keep)]
        y_f = [np.array([y_filt[j][i] for i in k]) for j, k in enumerate(keep)]
        l_f = [np.array([l_filt[j][i] for i in k]) for j, k in enumerate(keep)]
        Q_filt = [weighted_triangulation(P_filt[j], x_f[j], y_f[j], l_f[j]) for j in range(len(id_cams_off))]
        calc = [reprojection(P_filt[j], Q_filt[j]) for j in range(len(id_cams_off))]
        error = []
        for j in range(len(id_cams_off)):
            q_file = list(zip(x_f[j], y_f[j]))
            q_calc = list(zip(calc[j][0], calc[j][1]))
            with np.errstate(all='ignore'):
                error.append(np.mean([euclidean_distance(q_file[i], q_calc[i]) for i in range(len(q_file))])
                             if q_file else np.nan)
        error_min = np.nanmin(error)
        best_cams = int(np.nanargmin(error))
        nb_cams_excluded = nb_cams_excluded_filt[best_cams]
        Q = Q_filt[best_cams][:-1]
        nb_cams_off += 1
    if best_cams is not None:
        id_excluded_cams = id_cams_off_tot[best_cams]
    else:
        id_excluded_cams = np.arange(n_cams)
        nb_cams_excluded = n_cams
    if error_min > error_threshold:
        error_min = np.nan
        Q = np.array([np.nan, np.nan, np.nan])
    return Q, error_min, nb_cams_excluded, id_excluded_cams


def triangulate_trial(x, y, lik, P, likelihood_threshold=0.3, error_threshold=15, min_cameras=2):
    """x, y, lik: (frames, cams, keypoints). Returns Q (frames, keypoints, 3), error, excluded."""
    x, y, lik = x.copy(), y.copy(), lik.copy()
    with np.errstate(invalid='ignore'):
        low = lik < likelihood_threshold
    x[low] = np.nan
    y[low] = np.nan
    lik[low] = np.nan
    n_frames, n_cams, n_kpts = x.shape
    Q = np.full((n_frames, n_kpts, 3), np.nan)
    err = np.full((n_frames, n_kpts), np.nan)
    excl = np.zeros((n_frames, n_kpts))
    excluded_ids = []
    for f in range(n_frames):
        for k in range(n_kpts):
            q, e, n_ex, ids = triangulation_from_best_cameras(x[f, :, k], y[f, :, k], lik[f, :, k], P,
                                                              error_threshold, min_cameras)
            Q[f, k], err[f, k], excl[f, k] = q, e, n_ex
            excluded_ids.append(ids)
    return Q, err, excl, excluded_ids


def interpolate_zeros_nans(col, N, kind):
    """Pose2Sim's gap filling of one column: NaN (and exact 0) samples are interpolated with
    interp1d(kind, fill_value='extrapolate'); runs of more than N missing samples stay NaN."""
    col = np.asarray(col, dtype=float)
    mask = ~(np.isnan(col) | (col == 0))
    idx_good = np.where(mask)[0]
    f_interp = interpolate.interp1d(idx_good, col[idx_good], kind=kind, fill_value='extrapolate', bounds_error=False)
    col_interp = np.where(mask, col, f_interp(np.arange(len(col))))
    idx_notgood = np.where(~mask)[0]
    gaps = np.where(np.diff(idx_notgood) > 1)[0] + 1
    sequences = np.split(idx_notgood, gaps)
    if sequences[0].size > 0:
        for seq in sequences:
            if len(seq) > N:
                col_interp[seq] = np.nan
    return col_interp


def fill_gaps(Q, max_gap=10, kind='cubic'):
    out = Q.reshape(Q.shape[0], -1).copy()
    try:
        for j in range(out.shape[1]):
            out[:, j] = interpolate_zeros_nans(out[:, j], max_gap, kind)
    except ValueError:  # Pose2Sim skips interpolation of the whole person when a column fails
        return Q.copy()
    return out.reshape(Q.shape)


def zup2yup(Q):
    return Q[..., [1, 2, 0]]


BODY_25B_ORDER = [12, 14, 16, 22, 23, 24, 11, 13, 15, 19, 20, 21, 17, 18, 0, 6, 8, 10, 5, 7, 9]


def read_trc(path):
    rows = []
    with open(path) as f:
        for i, line in enumerate(f):
            if i < 5 or not line.strip():
                continue
            vals = line.rstrip('\n').split('\t')[2:]
            rows.append([float(v) if v not in ('', 'nan', 'NaN') else np.nan for v in vals])
    a = np.array(rows)
    return a.reshape(a.shape[0], -1, 3)


if __name__ == '__main__':
    import sys
    import time
    root = sys.argv[1] if len(sys.argv) > 1 else '../shared/data/pose2sim-demo'
    P = read_projections(os.path.join(root, 'S00_Calibration', 'Calib_qualisys.toml'))
    for trial, ref in [('S00_P00_T01_BalancingTrial', 'S00_P00_T01_BalancingTrial_0-100.trc'),
                       ('S00_P00_T00_StaticTrial', 'S00_P00_T00_StaticTrial_0-12.trc')]:
        tdir = os.path.join(root, 'S00_P00_SingleParticipant', trial)
        x, y, lik = read_pose_folder(os.path.join(tdir, 'pose-associated'), BODY_25B_ORDER)
        t0 = time.perf_counter()
        Q, err, excl, _ = triangulate_trial(x, y, lik, P)
        t1 = time.perf_counter()
        out = zup2yup(fill_gaps(Q))
        refQ = read_trc(os.path.join(tdir, 'pose-3d', ref))
        same_nan = np.array_equal(np.isnan(out), np.isnan(refQ))
        diff = np.nanmax(np.abs(out - refQ))
        with np.errstate(all='ignore'):
            print(f'{trial}: {t1 - t0:.3f} s, max |diff| {diff:.3e} m, NaN pattern equal: {same_nan}, '
                  f'missing before filling {np.isnan(Q[..., 0]).sum()}, after {np.isnan(out[..., 0]).sum()}, '
                  f'mean error {np.nanmean(np.nanmean(err, axis=1)):.3f} px, '
                  f'mean excluded {np.mean(np.mean(excl, axis=1)):.3f}')
