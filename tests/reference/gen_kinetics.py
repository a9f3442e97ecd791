#!/usr/bin/python3
"""Reference values for tests/kinetics: the natural quintic spline and OpenSim's low-pass filter.

Run with Debian's interpreter (python3-scipy 1.10.1):
    /usr/bin/python3 tests/reference/gen_kinetics.py
which rewrites tests/reference/kinetics_reference.hpp next to this script.

- Natural interpolating quintic spline (what GCVSPL computes with half-order 3 and error variance
  0): scipy.interpolate.make_interp_spline(x, y, k=5, bc_type=([(3, 0), (4, 0)], [(3, 0), (4, 0)]))
  evaluated with its derivatives 0..3 inside the knot range.
- OpenSim's third-order low-pass (Signal::LowpassIIR): coefficients from scipy.signal.butter(3,
  fc, fs=1/T) and the forward-backward pass from scipy.signal.lfilter, each pass started from the
  state that makes the first three outputs equal to the inputs (scipy.signal.lfiltic), which is
  OpenSim's initialisation.
"""
import os

import numpy as np
from scipy.interpolate import make_interp_spline
from scipy.signal import butter, lfilter, lfiltic

import cxx_emit

rng = np.random.default_rng(10)


def quintic_case(n):
    x = np.cumsum(rng.uniform(0.2, 1.5, n)) + rng.uniform(-2, 2)
    y = rng.normal(0.0, 1.0, n) * 10 ** rng.uniform(-1, 1)
    s = make_interp_spline(x, y, k=5, bc_type=([(3, 0.0), (4, 0.0)], [(3, 0.0), (4, 0.0)]))
    q = np.sort(np.concatenate([x, rng.uniform(x[0], x[-1], 30)]))
    return x, y, q, [s(q, nu) for nu in range(4)]


def opensim_pass(b, a, x):
    """One causal pass: y[0:3] = x[0:3], then the difference equation from index 3."""
    y = np.empty_like(x)
    y[:3] = x[:3]
    zi = lfiltic(b, a, y=y[2::-1], x=x[2::-1])
    y[3:], _ = lfilter(b, a, x[3:], zi=zi)
    return y


def opensim_lowpass(x, dt, fc):
    b, a = butter(3, fc, fs=1.0 / dt)
    y = opensim_pass(b, a, x)
    y = opensim_pass(b, a, y[::-1])
    return y[::-1], b, a


def main():
    body = []
    for i, n in enumerate([3, 6, 13, 40]):
        x, y, q, d = quintic_case(n)
        body.append(cxx_emit.array(f"quintic{i}_x", x))
        body.append(cxx_emit.array(f"quintic{i}_y", y))
        body.append(cxx_emit.array(f"quintic{i}_q", q))
        for nu in range(4):
            body.append(cxx_emit.array(f"quintic{i}_d{nu}", d[nu]))

    dt, fc = 1.0 / 60.0, 6.0
    t = np.arange(80) * dt
    sig = np.sin(2 * np.pi * 1.3 * t) + 0.3 * np.sin(2 * np.pi * 11.0 * t) + rng.normal(0, 0.05, t.size) + 2.0 * t
    filtered, b, a = opensim_lowpass(sig, dt, fc)
    body.append(f"inline constexpr double lowpass_dt = {cxx_emit.c_double(dt)};")
    body.append(f"inline constexpr double lowpass_fc = {cxx_emit.c_double(fc)};")
    body.append(cxx_emit.array("lowpass_b", b))
    body.append(cxx_emit.array("lowpass_a", a))
    body.append(cxx_emit.array("lowpass_in", sig))
    body.append(cxx_emit.array("lowpass_out", filtered))

    text = cxx_emit.header("Natural quintic splines (scipy make_interp_spline) and OpenSim's low-pass (scipy lfilter).",
                           "gen_kinetics.py", "mbk::test::kinetics_ref", "\n\n".join(body))
    out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "kinetics_reference.hpp")
    with open(out, "w") as f:
        f.write(text)


if __name__ == "__main__":
    main()
