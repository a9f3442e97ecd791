"""Timing shared by the peer scripts: best of N runs, as the mbk --peer modes report it
(bench/peer_timing.hpp): `best` in wall time, `best_cpu` in the process's CPU time (what to quote
on a shared machine; the peers run one thread)."""
import time


def _best(repeats, f, clock):
    t, out = float("inf"), None
    for _ in range(repeats):
        t0 = clock()
        out = f()
        t = min(t, clock() - t0)
    return t, out


def best(repeats, f):
    """(best wall seconds, last result) of `repeats` calls of f."""
    return _best(repeats, f, time.perf_counter)


def best_cpu(repeats, f):
    """(best CPU seconds of the process, last result) of `repeats` calls of f."""
    return _best(repeats, f, time.process_time)


def google_benchmark(binary, pattern, clock="cpu"):
    """{name: (seconds per iteration, the benchmark's JSON record)} of a Google Benchmark run;
    clock "cpu" reads its CPU time, "wall" its real time."""
    import json
    import subprocess
    out = subprocess.run([binary, f"--benchmark_filter={pattern}", "--benchmark_format=json",
                          "--benchmark_min_time=0.5"], check=True, capture_output=True, text=True).stdout
    res = {}
    for b in json.loads(out)["benchmarks"]:
        unit = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[b["time_unit"]]
        res[b["name"]] = (b["cpu_time" if clock == "cpu" else "real_time"] * unit, b)
    return res
