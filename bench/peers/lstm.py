#!/usr/bin/python3
"""OpenCap v0.3 augmenter networks: mbk vs PyTorch vs NumPy, side by side, one thread.

usage: bench/peers/lstm.py [--mbk build/bench/bin/mbk] [--frames 100,1000,10000]
                           [--keras ../shared/data/opencap-augmenter/keras]

Converts the lower- and upper-body Keras models with tools/keras_to_mbk.py, loads the same
weights into torch.nn.LSTM + torch.nn.Linear (torch.set_num_threads(1), inference mode) and into
a NumPy implementation (one GEMM per layer for the inputs, then h @ U per step), runs all three
on the same float32 input sequences, checks that the outputs agree to <= 1e-5 and prints the
best-of-N CPU time of each and the ratios. mbk is timed by `mbk nn run` (network only, after
loading), the peers by time.process_time around the forward pass.

Needs Debian's python3-torch, python3-numpy, python3-h5py (scripts/install-deps.sh --bench).
"""

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time

import numpy as np
import torch

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TOLERANCE = 1e-5


def load_mbk_folder(folder):
    """Layers of an mbk model folder as dicts of NumPy arrays (float32)."""
    with open(os.path.join(folder, "model.json"), encoding="utf-8") as f:
        model = json.load(f)
    layers = []
    for layer in model["layers"]:
        w = {k: np.load(os.path.join(folder, v)).astype(np.float32) for k, v in layer["weights"].items()}
        layers.append((layer["type"], w))
    return model["input_size"], layers


def torch_model(layers):
    """torch.nn.LSTM (stacked) + nn.Linear with the weights of an LSTM... + Dense stack."""
    lstms = [w for t, w in layers if t == "lstm"]
    dense = [w for t, w in layers if t == "dense"]
    assert len(dense) == 1 and layers[-1][0] == "dense", "expected LSTM layers then one Dense"
    units = lstms[0]["recurrent_kernel"].shape[0]
    lstm = torch.nn.LSTM(lstms[0]["kernel"].shape[0], units, num_layers=len(lstms), batch_first=True)
    linear = torch.nn.Linear(units, dense[0]["kernel"].shape[1])
    with torch.no_grad():
        for k, w in enumerate(lstms):
            # Keras and PyTorch share the gate order i, f, c (g), o; PyTorch stores W transposed
            # and has two biases (input and hidden), whose sum is Keras's one bias.
            getattr(lstm, f"weight_ih_l{k}").copy_(torch.from_numpy(w["kernel"].T.copy()))
            getattr(lstm, f"weight_hh_l{k}").copy_(torch.from_numpy(w["recurrent_kernel"].T.copy()))
            getattr(lstm, f"bias_ih_l{k}").copy_(torch.from_numpy(w["bias"]))
            getattr(lstm, f"bias_hh_l{k}").zero_()
        linear.weight.copy_(torch.from_numpy(dense[0]["kernel"].T.copy()))
        linear.bias.copy_(torch.from_numpy(dense[0]["bias"]))
    return lstm.eval(), linear.eval()


def numpy_forward(layers, x):
    """Keras LSTM (gates i, f, c, o) and Dense in float32 NumPy."""
    sigmoid = lambda v: 1.0 / (1.0 + np.exp(-v))
    h_seq = x
    for kind, w in layers:
        if kind == "dense":
            h_seq = h_seq @ w["kernel"] + w["bias"]
            continue
        u = w["recurrent_kernel"].shape[0]
        gates = h_seq @ w["kernel"] + w["bias"]
        h = np.zeros(u, np.float32)
        c = np.zeros(u, np.float32)
        out = np.empty((len(h_seq), u), np.float32)
        for t in range(len(h_seq)):
            z = gates[t] + h @ w["recurrent_kernel"]
            c = sigmoid(z[u:2 * u]) * c + sigmoid(z[:u]) * np.tanh(z[2 * u:3 * u])
            h = sigmoid(z[3 * u:]) * np.tanh(c)
            out[t] = h
        h_seq = out
    return h_seq


def best_cpu(fn, repeat):
    best, result = float("inf"), None
    for _ in range(repeat):
        t0 = time.process_time()
        result = fn()
        best = min(best, time.process_time() - t0)
    return best, result


def run_mbk(mbk, folder, x, repeat, tmp):
    src, dst = os.path.join(tmp, "in.npy"), os.path.join(tmp, "out.npy")
    np.save(src, x)
    proc = subprocess.run([mbk, "nn", "run", folder, src, dst, "--repeat", str(repeat)],
                          capture_output=True, text=True, check=True)
    m = re.search(r"best of \d+: ([0-9.]+) ms CPU", proc.stderr)
    if not m:
        sys.exit(f"lstm.py: unexpected output of mbk nn run: {proc.stderr}")
    return float(m.group(1)) / 1e3, np.load(dst)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--mbk", default=os.path.join(ROOT, "build", "bench", "bin", "mbk"))
    parser.add_argument("--frames", default="100,1000,10000")
    parser.add_argument("--keras", default=os.path.join(ROOT, "..", "shared", "data", "opencap-augmenter", "keras"))
    parser.add_argument("--no-numpy", action="store_true", help="skip the (slow) NumPy peer")
    args = parser.parse_args()
    torch.set_num_threads(1)
    frames = [int(f) for f in args.frames.split(",")]
    rng = np.random.default_rng(0)
    with tempfile.TemporaryDirectory() as tmp:
        models = {}
        for body in ("lower", "upper"):
            folder = os.path.join(tmp, body)
            subprocess.run([sys.executable, os.path.join(ROOT, "tools", "keras_to_mbk.py"),
                            os.path.join(args.keras, f"v0.3_{body}"), folder], check=True, capture_output=True)
            inputs, layers = load_mbk_folder(folder)
            models[body] = (folder, inputs, layers, torch_model(layers))
        print(f"torch {torch.__version__}, {torch.get_num_threads()} thread; numpy {np.__version__}; CPU time, best of N")
        print(f"{'frames':>7} {'mbk ms':>9} {'torch ms':>9} {'numpy ms':>9} {'torch/mbk':>9} {'numpy/mbk':>9} "
              f"{'max |mbk-torch|':>15} {'max |numpy-torch|':>17}")
        for n in frames:
            repeat = 5 if n <= 1000 else 2
            t_mbk = t_torch = t_numpy = 0.0
            err_mbk = err_numpy = 0.0
            for body, (folder, inputs, layers, (lstm, linear)) in models.items():
                x = rng.standard_normal((n, inputs)).astype(np.float32)  # standardised features
                with torch.inference_mode():
                    xt = torch.from_numpy(x).unsqueeze(0)
                    tt, yt = best_cpu(lambda: linear(lstm(xt)[0]), repeat)
                yt = yt[0].numpy()
                tm, ym = run_mbk(args.mbk, folder, x, repeat, tmp)
                t_torch += tt
                t_mbk += tm
                err_mbk = max(err_mbk, float(np.abs(ym - yt).max()))
                if not args.no_numpy:
                    tn, yn = best_cpu(lambda: numpy_forward(layers, x), 1 if n > 1000 else 2)
                    t_numpy += tn
                    err_numpy = max(err_numpy, float(np.abs(yn - yt).max()))
            numpy_ms = f"{t_numpy * 1e3:9.1f}" if not args.no_numpy else f"{'-':>9}"
            numpy_ratio = f"{t_numpy / t_mbk:9.1f}" if not args.no_numpy else f"{'-':>9}"
            print(f"{n:>7} {t_mbk * 1e3:9.1f} {t_torch * 1e3:9.1f} {numpy_ms} {t_torch / t_mbk:9.1f} {numpy_ratio} "
                  f"{err_mbk:15.2e} {err_numpy:17.2e}")
            if err_mbk > TOLERANCE or (not args.no_numpy and err_numpy > TOLERANCE):
                sys.exit(f"lstm.py: outputs disagree by more than {TOLERANCE} at {n} frames")
    return 0


if __name__ == "__main__":
    sys.exit(main())
