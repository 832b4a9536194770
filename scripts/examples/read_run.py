#!/usr/bin/python3
"""Read an agitated-bed run file (docs/data-format.md) with h5py and numpy.

Prints the attrition table of every measurement system, the impeller
torque while measured, and W(I=1) of one system recomputed from the stored
interval tables with the method's formula (the cumulative reading, intervals
counted from the first stored row, where blade 1's tip is on the sectors'
centre line):

    W(I=1) = K_N sum_c sum_n chi_cn (tau_cn / tau_ref)^beta
             [G_cn^(phi beta) - G_c(n-1)^(phi beta)],
    G_cn = strain of cell c summed over intervals 1..n.

Usage: read_run.py RUN.h5 [--system K]
Debian packages: python3-h5py, python3-numpy (scripts/install-deps.sh).
"""
import argparse
import math
import sys

import h5py
import numpy as np


def scalar(f, path):
    """Numbers are stored as 1-element arrays, strings as scalars."""
    v = f[path][()]
    if isinstance(v, bytes):
        return v.decode()
    return v.item() if np.ndim(v) == 0 else v[0].item()


def text_or(f, path, default):
    """A string key that older run files may lack."""
    return scalar(f, path) if path in f else default


def attrition_one_revolution(law, mass_fraction, tau_Pa, strain):
    """The cumulative reading of the method's Eq. 6; tables are intervals x cells."""
    pb = law["phi"] * law["beta"]
    intervals, cells = strain.shape
    w = 0.0
    for c in range(cells):
        accumulated, previous_power = 0.0, 0.0
        for n in range(intervals):
            accumulated += strain[n, c]
            power = math.pow(accumulated, pb)
            if mass_fraction[n, c] > 0 and tau_Pa[n, c] > 0:
                w += mass_fraction[n, c] * math.pow(tau_Pa[n, c] / law["tau_ref_Pa"], law["beta"]) * (power - previous_power)
            previous_power = power
    return law["K_N"] * w


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", help="run file written by agitated_bed")
    ap.add_argument("--system", type=int, default=None, help="system to recompute W(I=1) for [default: theta_sec 25 deg, n_d 3, or 0]")
    a = ap.parse_args()
    try:
        f = h5py.File(a.run, "r")
    except OSError as e:
        sys.exit(f"read_run.py: cannot open {a.run}: {e}")
    try:
        with f:
            report(f, a)
    except (KeyError, OSError, RuntimeError, ValueError, IndexError) as e:
        sys.exit(f"read_run.py: {a.run} is not a readable agitated-bed run file ({type(e).__name__}: {e})")


def report(f, a):
    if "measurement/count" not in f:
        sys.exit(f"read_run.py: {a.run} holds no /measurement (not a finished agitated-bed run)")
    law = {"tau_ref_Pa": scalar(f, "config/attrition.tau_ref_MPa") * 1e6, "K_N": scalar(f, "config/attrition.K_N"),
           "phi": scalar(f, "config/attrition.phi"), "beta": scalar(f, "config/attrition.beta")}
    pb = law["phi"] * law["beta"]
    count = scalar(f, "measurement/count")
    if a.system is not None and not 0 <= a.system < count:
        sys.exit(f"read_run.py: --system {a.system} out of range [0, {count - 1}]")
    print(f"{'theta_sec [deg]':>16} {'n_d':>4} {'N_p,ave':>9} {'W(I=1) [%]':>12} {'W(I=10) [%]':>12} {'W(I=100) [%]':>13}")
    systems = []
    for k in range(count):
        g = f[f"measurement/{k:02d}"]
        sector, nd, w = scalar(g, "sector_deg"), scalar(g, "divisions"), scalar(g, "W_I1_percent")
        systems.append((sector, nd))
        print(f"{sector:16g} {nd:4d} {scalar(g, 'Np_ave'):9.4g} {w:12.5g} {w * 10 ** pb:12.5g} {w * 100 ** pb:13.5g}")

    phase = f["timeseries/phase"][:]
    torque = f["timeseries/impeller_torque_z_Nm"][:][phase >= 1]
    if torque.size:
        print(f"impeller torque while measured [N m]: mean {torque.mean():.6g}, std {torque.std():.6g}, "
              f"min {torque.min():.6g}, max {torque.max():.6g} ({torque.size} samples; "
              f"run file: {scalar(f, 'results/mean_impeller_torque_z_Nm'):.6g})")

    k = a.system
    if k is None:
        k = next((i for i, s in enumerate(systems) if s == (25.0, 3)), 0)
    g = f[f"measurement/{k:02d}"]
    # Files before the estimator keys were written measured with these.
    estimator = text_or(f, "config/measurement.stress_estimator", "full")
    attrition_sum = text_or(f, "config/measurement.attrition_sum", "cumulative")
    w = attrition_one_revolution(law, g["mass_fraction"][:], g["tau_D_Pa"][:], g["strain"][:])
    print(f"system {k} (theta_sec {systems[k][0]:g} deg, n_d {systems[k][1]}): "
          f"W(I=1) recomputed {w!r} %, stored {scalar(g, 'W_I1_percent')!r} % "
          f"(estimators: {estimator}, {attrition_sum})")
    if attrition_sum != "cumulative":
        print("  the recomputation is the cumulative reading; the stored W is the interval-powers one, so they differ")


if __name__ == "__main__":
    main()
