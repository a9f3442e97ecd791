#!/usr/bin/python3
"""File formats, mbk against Python in one run (Debian's python3, json, numpy, pandas).

    /usr/bin/python3 bench/peers/formats.py [path/to/bench_formats]

Work compared (the same inputs on both sides):
  * OpenPose JSON: the 400 files of the shared balancing trial (pose-associated/, 4 cameras x 100
    frames) into a cameras x frames x 25 x 3 array, NaN where a camera has no person: json.load per
    file, as Pose2Sim does, against mbk::io::read_pose_trial.
  * TRC read: a generated 10,000-frame x 64-marker file at full precision, read as Pose2Sim does
    (header lines, then pandas.read_csv(sep='\\t', skiprows=4)), against mbk::io::read_trc.
  * TRC write: the same trajectory written as Pose2Sim's make_trc does (header text, then
    DataFrame.to_csv(sep='\\t', header=None) with Python's repr of each float), against
    mbk::io::write_trc at repr precision ({0}) and at 17 significant digits.
  * MOT read / write: a generated 10,000-row x 64-column file: pandas.read_csv(sep='\t',
    skiprows=<header lines>) after scanning for endheader, as Pose2Sim and OpenCap's utilities do,
    and the header text then DataFrame.to_csv, against mbk::io::read_storage / write_storage.
  * NPY read / write: a 10,000 x 192 float64 array, numpy.load / numpy.save against
    mbk::io::read_npy / write_npy (with fsync before the rename, the default, and without:
    io::durability::unsynced; np.save does not fsync).
Times are the best of several repetitions, as process CPU time (Python: time.process_time; mbk:
Google Benchmark's CPU time per iteration) and wall time. Ratio = Python time / mbk time, on CPU
time: on a shared machine wall time mostly measures the other processes.
"""
import glob
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
import pandas as pd

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BENCH = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build", "bench", "bench", "bench_formats")
TRIAL = os.path.join(ROOT, "..", "shared", "data", "pose2sim-demo", "S00_P00_SingleParticipant",
                     "S00_P00_T01_BalancingTrial", "pose-associated")
FRAMES, MARKERS, RATE = 10000, 64, 60
MOT_ROWS, MOT_COLUMNS = 10000, 64


def best(f, repeat):
    """Best (wall, CPU) seconds of `repeat` runs of f."""
    wall, cpu = [], []
    for _ in range(repeat):
        w, c = time.perf_counter(), time.process_time()
        f()
        cpu.append(time.process_time() - c)
        wall.append(time.perf_counter() - w)
    return min(wall), min(cpu)


def read_trial_python():
    cams = sorted(glob.glob(os.path.join(TRIAL, "*_json")))
    files = [sorted(glob.glob(os.path.join(c, "*.json"))) for c in cams]
    out = np.full((len(cams), len(files[0]), 25, 3), np.nan)
    for c, cam_files in enumerate(files):
        for f, path in enumerate(cam_files):
            with open(path) as fh:
                people = json.load(fh)["people"]
            if people and "pose_keypoints_2d" in people[0]:
                out[c, f] = np.asarray(people[0]["pose_keypoints_2d"], dtype=float).reshape(25, 3)
    return out


def trc_frame():
    """The trajectory of bench_formats.cpp's recipe: random walks in metres (numpy's generator)."""
    rng = np.random.default_rng(42)
    data = np.cumsum(rng.normal(0, 0.002, size=(FRAMES, 3 * MARKERS)), axis=0) + rng.uniform(-1, 1, 3 * MARKERS)
    df = pd.DataFrame(data)
    df.insert(0, "Time", np.arange(FRAMES) / RATE)
    df.index = np.arange(1, FRAMES + 1)
    return df


def trc_header(name):
    markers = [f"marker_{m}" for m in range(MARKERS)]
    return "\n".join([
        f"PathFileType\t4\t(X/Y/Z)\t{name}",
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames",
        f"{RATE}\t{RATE}\t{FRAMES}\t{MARKERS}\tm\t{RATE}\t0\t{FRAMES}",
        "Frame#\tTime\t" + "\t\t\t".join(markers) + "\t\t",
        "\t\t" + "\t".join(f"X{i + 1}\tY{i + 1}\tZ{i + 1}" for i in range(MARKERS))]) + "\n"


def write_trc_python(df, path):
    # Pose2Sim's make_trc: the header text, then the frame index and every column via to_csv.
    with open(path, "w") as f:
        f.write(trc_header(os.path.basename(path)))
        df.to_csv(f, sep="\t", index=True, header=None, lineterminator="\n")


def read_trc_python(path):
    with open(path) as f:
        header = [next(f) for _ in range(5)]
    keys, values = header[1].split("\t"), header[2].split("\t")
    rate = float(dict(zip(keys, values))["DataRate"])
    df = pd.read_csv(path, sep="\t", skiprows=4)
    return rate, df


def mot_frame():
    """bench_formats.cpp's storage recipe: random walks (radians), time at 100 Hz."""
    rng = np.random.default_rng(7)
    df = pd.DataFrame(np.cumsum(rng.normal(0, 0.01, size=(MOT_ROWS, MOT_COLUMNS)), axis=0),
                      columns=[f"coordinate_{j}" for j in range(MOT_COLUMNS)])
    df.insert(0, "time", np.arange(MOT_ROWS) / 100)
    return df


def write_mot_python(df, path):
    with open(path, "w") as f:
        f.write(f"Coordinates\nversion=1\nnRows={len(df)}\nnColumns={df.shape[1]}\ninDegrees=no\nendheader\n")
        df.to_csv(f, sep="\t", index=False, lineterminator="\n")


def read_mot_python(path):
    with open(path) as f:
        skip = 0
        for line in f:
            skip += 1
            if line.strip() == "endheader":
                break
    return pd.read_csv(path, sep="\t", skiprows=skip)


def run_mbk(trc_path, mot_path, npy_path):
    env = dict(os.environ, MBK_BENCH_TRC=trc_path, MBK_BENCH_MOT=mot_path, MBK_BENCH_NPY=npy_path)
    out = subprocess.run([BENCH, "--benchmark_format=json", "--benchmark_repetitions=5",
                          "--benchmark_report_aggregates_only=false"], env=env, check=True,
                         capture_output=True, text=True).stdout
    best_time = {}
    for b in json.loads(out)["benchmarks"]:
        if b.get("run_type") != "iteration":
            continue
        scale = {"ms": 1e-3, "us": 1e-6, "ns": 1e-9, "s": 1.0}[b["time_unit"]]
        name = b["run_name"]
        wall, cpu = best_time.get(name, (float("inf"), float("inf")))
        best_time[name] = (min(wall, b["real_time"] * scale), min(cpu, b["cpu_time"] * scale))
    return best_time


def main():
    if not os.path.exists(BENCH):
        sys.exit(f"formats.py: {BENCH} not found; build it with: cmake --preset bench && cmake --build --preset bench")
    with tempfile.TemporaryDirectory() as tmp:
        trc = os.path.join(tmp, "bench_10000x64.trc")
        df = trc_frame()
        py_write = best(lambda: write_trc_python(df, trc), 3)
        size_mb = os.path.getsize(trc) / 1e6
        py_read = best(lambda: read_trc_python(trc), 3)
        rate, back = read_trc_python(trc)
        assert back.shape == (FRAMES, 2 + 3 * MARKERS), back.shape
        py_json = best(read_trial_python, 5) if os.path.isdir(TRIAL) else None
        mot = os.path.join(tmp, "bench_10000x64.mot")
        mdf = mot_frame()
        py_mot_write = best(lambda: write_mot_python(mdf, mot), 3)
        py_mot_read = best(lambda: read_mot_python(mot), 3)
        assert read_mot_python(mot).shape == (MOT_ROWS, MOT_COLUMNS + 1)
        npy = os.path.join(tmp, "bench_10000x192.npy")
        array = df.to_numpy()[:, 1:].copy()
        py_npy_write = best(lambda: np.save(npy, array), 5)
        py_npy_read = best(lambda: np.load(npy), 5)
        mbk = run_mbk(trc, mot, npy)

    rows = []
    if py_json is not None:
        rows.append(("OpenPose JSON, 400 files -> Keypoints2D", py_json, mbk["BM_ReadPoseTrial"], 5))
    rows.append((f"TRC read, 10,000 x 64 ({size_mb:.1f} MB)", py_read, mbk["BM_ReadTrc"], 5))
    rows.append(("TRC write, repr digits (Pose2Sim's text)", py_write, mbk["BM_WriteTrc/0"], 10))
    rows.append(("TRC write, 17 significant digits", py_write, mbk["BM_WriteTrc/17"], 10))
    rows.append(("MOT read, 10,000 x 64", py_mot_read, mbk["BM_ReadMot"], 0))
    rows.append(("MOT write, repr digits", py_mot_write, mbk["BM_WriteMot/0"], 0))
    rows.append(("MOT write, 17 significant digits", py_mot_write, mbk["BM_WriteMot/17"], 0))
    rows.append(("NPY read, 10,000 x 192 float64", py_npy_read, mbk["BM_ReadNpy"], 0))
    rows.append(("NPY write, fsync + rename (default)", py_npy_write, mbk["BM_WriteNpy/0"], 0))
    rows.append(("NPY write, rename only (unsynced)", py_npy_write, mbk["BM_WriteNpy/1"], 0))
    load = os.getloadavg()[0]
    print(f"load average {load:.1f} on {os.cpu_count()} cores; ratio = python / mbk, on CPU time "
          "(wall time in parentheses; it is only meaningful on an idle machine)")
    print(f"{'work':44s} {'python':>9s} {'mbk':>9s} {'ratio':>6s}  {'wall ratio':>10s} {'goal':>5s}")
    ok = True
    for name, (py_wall, py_cpu), (our_wall, our_cpu), goal in rows:
        ratio = py_cpu / our_cpu
        ok &= ratio >= goal
        verdict = ("" if not goal else f"{'>=' + str(goal):>5s} {'ok' if ratio >= goal else 'BELOW GOAL'}")
        print(f"{name:44s} {py_cpu * 1e3:7.1f}ms {our_cpu * 1e3:7.2f}ms {ratio:5.1f}x  ({py_wall / our_wall:7.1f}x) {verdict}")
    print("(python: json.load per file / pandas.read_csv / DataFrame.to_csv / np.load / np.save; best of "
          "repetitions; goals are issue 3's, for JSON and TRC)")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
