#!/usr/bin/python3
"""Plot the Allan-deviation curves written by `navmc imu allan -o FILE.h5`.

Draws, for the gyros and the accelerometers, each axis' overlapping Allan deviation with
the configured IEEE Std 952 asymptotes: white noise N/sqrt(tau), the bias-instability floor
0.664 B, and rate random walk K sqrt(tau/3) when configured. Uses Debian's python3-h5py,
python3-numpy and python3-matplotlib (run with /usr/bin/python3).

    tools/plot_allan.py results/allan_tactical_rlg.h5 [-o results/allan_tactical_rlg.png]
"""
import argparse
import math
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

FLOOR = math.sqrt(2.0 * math.log(2.0) / math.pi)  # 0.664
RAD2DEG = 180.0 / math.pi
DISPLAY = {  # triad -> (scale from SI rate units, label)
    "gyro": (RAD2DEG * 3600.0, "Allan deviation [deg/h]"),
    "accel": (1.0 / 9.80665e-6, "Allan deviation [ug]"),
}


def plot_triad(ax, group, triad):
    scale, label = DISPLAY[triad]
    colours = {"x": "tab:blue", "y": "tab:orange", "z": "tab:green"}
    tau_all = []
    for axis in ("x", "y", "z"):
        g = group[axis]
        tau = g["tau"][:]
        adev = g["adev"][:]
        tau_all.append(tau)
        ax.loglog(tau, adev * scale, color=colours[axis], label=f"{axis} (N est {g.attrs['N_estimated']:.3g}, "
                  f"B est {g.attrs['B_estimated'] * scale:.3g}; display units)")
    g = group["x"]
    tau = np.unique(np.concatenate(tau_all))
    N, B, K = g.attrs["N_configured"], g.attrs["B_configured"], g.attrs["K_configured"]
    if N > 0:
        ax.loglog(tau, N / np.sqrt(tau) * scale, "k--", lw=1, label="configured N/sqrt(tau)")
    if B > 0:
        ax.loglog(tau, np.full_like(tau, FLOOR * B * scale), "k:", lw=1, label="configured 0.664 B")
        ax.axvspan(g.attrs["flicker_tau_min_s"], g.attrs["flicker_tau_max_s"], color="0.93", zorder=0,
                   label="flicker band")
    if K > 0:
        ax.loglog(tau, K * np.sqrt(tau / 3.0) * scale, "k-.", lw=1, label="configured K sqrt(tau/3)")
    ax.set_xlim(tau.min(), tau.max())
    ax.set_xlabel("tau [s]")
    ax.set_ylabel(label)
    ax.set_title(triad)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("h5", help="file written by navmc imu allan -o")
    p.add_argument("-o", "--output", help="PNG to write (default: beside the input)")
    a = p.parse_args()
    out = a.output or os.path.splitext(a.h5)[0] + ".png"
    with h5py.File(a.h5, "r") as f:
        fig, axes = plt.subplots(1, 2, figsize=(13, 5))
        for ax, triad in zip(axes, ("gyro", "accel")):
            plot_triad(ax, f[triad], triad)
        grade = f.attrs.get("grade", "")
        hours = f.attrs.get("hours", float("nan"))
        rate = f.attrs.get("rate_hz", float("nan"))
        fig.suptitle(f"navmc imu allan: {grade}, static {hours:g} h at {rate:g} Hz")
        fig.tight_layout()
        fig.savefig(out, dpi=110)
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
