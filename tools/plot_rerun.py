#!/usr/bin/python3
"""Plot a rerun file written by `navmc rerun RESULTS.h5 --run K`: one run, explained.

Figures (PNG), for every filter of the run (or --filter NAME), at every aiding epoch:

- <filter>_rerun_<block>.png: the estimation error of each axis with the filter's ±3σ, the
  y-range fitted to this run (its 99.5th percentile of |error| and 95th of 3σ, so a start with a
  large initial σ does not flatten the rest); epochs the filter was not updated at (an outage,
  an invalid fix) shaded, the divergence time of a diverged run marked.
- <filter>_rerun_innovations_<type>.png: every update's innovation ν per component with its
  ±3√S_ii from the innovation covariance S the update used, and the NIS (νᵀS⁻¹ν) per update
  against its χ²(dim) 99 % band with a moving average against that average's band; an
  innovation the filter refused (outside its gate: where it diverged) drawn as a red cross.
- <filter>_rerun_nees.png: the NEES at every epoch, full state and per block, against the
  per-epoch χ² 99 % bands (one run: a consistent filter leaves 1 % of epochs outside).
- <filter>_rerun_truth.png: the true trajectory of the filter's IMU (ground track, height,
  attitude, speed), for the manoeuvres the errors follow.
- <filter>_rerun_sensors.png: the true IMU errors (biases and scale factors, as the world had
  them) against the filter's estimate with its ±3σ.

Displayed units: position m, velocity m/s, attitude deg, accelerometer bias µg, gyro bias
deg/h, scale factors ppm. A file that is not a rerun file exits with status 2.

    tools/plot_rerun.py results/paper_case_run7.h5 [-o OUTDIR] [--filter radar|egi]

OUTDIR defaults to <file stem>_plots/ next to the file. Uses Debian's python3-h5py,
python3-numpy and python3-matplotlib (run with /usr/bin/python3).
"""
import argparse
import math
import os
import sys

import h5py
import numpy as np

from plot_campaign import BLOCKS, DISPLAY, FILE_UNITS, plt

RAD2DEG = 180.0 / math.pi
# measurement unit in the file -> (scale, displayed unit)
MEAS_DISPLAY = {"m": (1.0, "m"), "m/s": (1.0, "m/s"), "rad": (RAD2DEG, "deg")}
AXES_NED = ("N", "E", "D")
BAND = 0.99  # two-sided probability of every χ² band drawn


# ---- χ² quantiles (exact, without SciPy) --------------------------------------------------

def gamma_p(a, x):
    """Regularized lower incomplete gamma P(a, x) (Numerical Recipes' series / continued fraction)."""
    if x <= 0.0:
        return 0.0
    ln = -x + a * math.log(x) - math.lgamma(a)
    if x < a + 1.0:
        term = total = 1.0 / a
        n = a
        for _ in range(10000):
            n += 1.0
            term *= x / n
            total += term
            if abs(term) < abs(total) * 1e-15:
                break
        return total * math.exp(ln)
    tiny = 1e-300
    b = x + 1.0 - a
    c = 1.0 / tiny
    d = 1.0 / b
    h = d
    for i in range(1, 10000):
        an = -i * (i - a)
        b += 2.0
        d = an * d + b
        d = tiny if abs(d) < tiny else d
        c = b + an / c
        c = tiny if abs(c) < tiny else c
        d = 1.0 / d
        delta = d * c
        h *= delta
        if abs(delta - 1.0) < 1e-15:
            break
    return 1.0 - math.exp(ln) * h


def chi2_quantile(p, dof):
    """x with P(χ²(dof) ≤ x) = p, by bisection on the exact CDF."""
    lo, hi = 0.0, max(10.0, dof + 20.0 * math.sqrt(2.0 * dof))
    while gamma_p(dof / 2.0, hi / 2.0) < p:
        hi *= 2.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if gamma_p(dof / 2.0, mid / 2.0) < p:
            lo = mid
        else:
            hi = mid
        if hi - lo < 1e-12 * hi:
            break
    return 0.5 * (lo + hi)


def chi2_band(dof, n=1):
    """The two-sided BAND interval of the mean of n independent χ²(dof) draws."""
    return (chi2_quantile((1.0 - BAND) / 2.0, n * dof) / n, chi2_quantile((1.0 + BAND) / 2.0, n * dof) / n)


# ---- the file -----------------------------------------------------------------------------

def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def spans(t, flag):
    """Contiguous [t_first, t_last] spans of the epochs where flag is true."""
    out = []
    start = None
    for k in range(len(t)):
        if flag[k] and start is None:
            start = k
        if start is not None and (not flag[k] or k == len(t) - 1):
            end = k if flag[k] else k - 1
            out.append((t[start], t[end]))
            start = None
    return out


def top_legend(fig, axes, ncol=4):
    """One legend for the figure under its two-line title (handles of `axes`, each label
    once), and the axes laid out below it."""
    handles, labels = [], []
    for a in axes:
        for h, lab in zip(*a.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    height = fig.get_size_inches()[1]
    fig.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, 1.0 - 0.52 / height), ncol=ncol, fontsize=8,
               frameon=False)
    rows = math.ceil(len(labels) / ncol)
    fig.tight_layout(rect=(0.0, 0.0, 1.0, 1.0 - (0.3 + 0.2 * rows) / height))


def fitted_limit(err, sig3):
    """Half-range of a y-axis fitted to one run's error and 3σ (finite values only)."""
    e = np.abs(err[np.isfinite(err)])
    s = sig3[np.isfinite(sig3)]
    lim = max(np.percentile(e, 99.5) if e.size else 0.0, np.percentile(s, 95) if s.size else 0.0)
    return 1.2 * lim if lim > 0 else 1.0


class RerunPlotter:
    def __init__(self, f, flt, outdir):
        self.f = f
        self.flt = flt
        self.outdir = outdir
        self.written = []
        self.g = f[f"timeseries/{flt}"]
        self.t = self.g["t_s"][()]
        self.run = int(f["runs/index"][0])
        self.status = int(f["runs/status"][0])
        self.reason = text(f["runs/reason"][0]) if "runs/reason" in f else ""
        self.end = float(f["runs/end_time_s"][0])
        self.campaign = text(f.attrs.get("campaign_name", "campaign"))
        # The epochs the run reached; the divergence time of a run that did not end ok.
        self.reached = np.isfinite(self.g["nees"][0])
        self.unaided = self.reached & (self.g["aided"][0] == 0)
        self.diverged_at = None if self.status == 0 else self.end
        state = {0: "ok", 1: "diverged", 2: "failed"}.get(self.status, str(self.status))
        self.run_label = f"run {self.run} ({state}{'' if self.status == 0 else f' at {self.end:.3g} s'})"

    def save(self, fig, name):
        path = os.path.join(self.outdir, f"{self.flt}_rerun_{name}.png")
        fig.savefig(path, dpi=120)
        plt.close(fig)
        self.written.append(path)

    def suptitle(self, fig, title):
        fig.suptitle(f"{title}\n{self.campaign}, {self.flt} filter, {self.run_label}", fontsize=10)

    def mark(self, a, legend=False):
        """Shades the unaided epochs and marks the divergence on one axes."""
        for k, (t0, t1) in enumerate(spans(self.t, self.unaided)):
            a.axvspan(t0 - 0.5 * self.dt(), t1 + 0.5 * self.dt(), color="0.85", lw=0,
                      label="not updated" if legend and k == 0 else None)
        if self.diverged_at is not None:
            a.axvline(self.diverged_at, color="r", lw=1, ls=":", label="diverged" if legend else None)

    def dt(self):
        return float(self.t[1] - self.t[0]) if len(self.t) > 1 else 0.0

    # ---- errors against ±3σ ----------------------------------------------------------------

    def error_figures(self):
        for b in BLOCKS:
            if f"error/{b}" not in self.g:
                continue
            scale, unit, title, axes = DISPLAY[b]
            err = self.g[f"error/{b}"][0] * scale
            sig3 = 3.0 * self.g[f"sigma/{b}"][0] * scale
            fig, ax = plt.subplots(3, 1, sharex=True, figsize=(8, 7.5))
            for j in range(3):
                a = ax[j]
                self.mark(a, legend=j == 0)
                a.plot(self.t, err[:, j], lw=0.9, color="tab:blue", label="error")
                a.plot(self.t, sig3[:, j], lw=0.9, ls="--", color="r", label="±3σ (filter P)")
                a.plot(self.t, -sig3[:, j], lw=0.9, ls="--", color="r")
                lim = fitted_limit(err[:, j], sig3[:, j])
                a.set_ylim(-lim, lim)
                outside = np.abs(err[:, j]) > sig3[:, j]
                n = int(np.sum(np.isfinite(err[:, j])))
                a.set_ylabel(f"{axes[j]} [{unit}]")
                a.text(0.01, 0.96, f"outside 3σ at {100.0 * np.sum(outside) / max(n, 1):.2g} % of {n} epochs",
                       transform=a.transAxes, fontsize=8, va="top", zorder=5, bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="none", alpha=0.85))
                a.grid(True, alpha=0.3)
            ax[-1].set_xlabel("time [s]")
            self.suptitle(fig, f"{title} and ±3σ at every aiding epoch (y-range fitted to the run)")
            top_legend(fig, [ax[0]])
            self.save(fig, b)

    # ---- innovations with their bounds -----------------------------------------------------

    def innovation_figures(self):
        ig = self.g.get("innovations")
        if ig is None:
            print(f"note: /timeseries/{self.flt}/innovations missing (a rerun by an older navmc?): skipped")
            return
        for ty in ig:
            g = ig[ty]
            t = g["t_s"][()]
            if t.size == 0:
                print(f"note: no {ty} update in the run: skipped")
                continue
            nu, S, nis, rej = g["nu"][()], g["S"][()], g["nis"][()], g["rejected"][()].astype(bool)
            unit = text(g["nu"].attrs.get("units", ""))
            scale, shown = MEAS_DISPLAY.get(unit, (1.0, unit))
            dim = nu.shape[1]
            names = AXES_NED if dim == 3 else [str(i) for i in range(dim)]
            sig3 = 3.0 * np.sqrt(np.einsum("uii->ui", S)) * scale
            fig, ax = plt.subplots(dim + 1, 1, sharex=True, figsize=(8, 2.2 * (dim + 1) + 0.6))
            for j in range(dim):
                a = ax[j]
                self.mark(a, legend=j == 0)
                a.plot(t[~rej], nu[~rej, j] * scale, ".", ms=1.5 if t.size > 500 else 4, color="tab:blue",
                       label="innovation ν")
                a.plot(t, sig3[:, j], lw=0.9, ls="--", color="r", label="±3√S (filter)")
                a.plot(t, -sig3[:, j], lw=0.9, ls="--", color="r")
                if rej.any():
                    a.plot(t[rej], nu[rej, j] * scale, "x", color="r", ms=8, mew=2, label="refused")
                lim = fitted_limit(nu[~rej, j] * scale, sig3[~rej, j])
                if rej.any():
                    lim = max(lim, 1.1 * float(np.max(np.abs(nu[rej, j] * scale))))
                a.set_ylim(-lim, lim)
                outside = np.abs(nu[~rej, j] * scale) > sig3[~rej, j]
                a.text(0.01, 0.96, f"outside 3√S at {100.0 * np.mean(outside):.2g} % of {int(np.sum(~rej))} updates",
                       transform=a.transAxes, fontsize=8, va="top", zorder=5, bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="none", alpha=0.85))
                a.set_ylabel(f"{names[j]} [{shown}]")
                a.grid(True, alpha=0.3)
            a = ax[dim]
            self.mark(a)
            lo, hi = chi2_band(dim)
            ok = ~rej
            a.semilogy(t[ok], nis[ok], ".", ms=1.5 if t.size > 500 else 4, color="0.45", label="NIS per update")
            a.axhspan(lo, hi, color="tab:green", alpha=0.12, lw=0, label=f"χ²({dim}) {BAND:.0%} band")
            w = int(min(50, max(1, ok.sum() // 5)))
            if ok.sum() >= w > 1:
                avg = np.convolve(nis[ok], np.ones(w) / w, mode="valid")
                ta = t[ok][w - 1:]
                mlo, mhi = chi2_band(dim, w)
                a.semilogy(ta, avg, lw=1.2, color="k", label=f"mean of the last {w}")
                a.axhline(mlo, color="k", lw=0.8, ls="--")
                a.axhline(mhi, color="k", lw=0.8, ls="--", label=f"its {BAND:.0%} band")
            if rej.any():
                a.semilogy(t[rej], nis[rej], "x", color="r", ms=8, mew=2, label="refused")
                a.set_ylim(top=max(a.get_ylim()[1], 3.0 * float(np.max(nis[rej]))))
            inside = np.mean((nis[ok] >= lo) & (nis[ok] <= hi)) if ok.any() else float("nan")
            a.set_ylabel("NIS [-]")
            a.set_xlabel("time [s]")
            a.grid(True, alpha=0.3)
            a.set_title(f"NIS mean {np.mean(nis[ok]):.3g} (dof {dim}), inside its per-update band at "
                        f"{100.0 * inside:.3g} % (expected {100.0 * BAND:.0f} %)", fontsize=9)
            self.suptitle(fig, f"Innovations of {ty} with their bounds from S")
            top_legend(fig, [ax[0], ax[dim]])
            self.save(fig, f"innovations_{ty}")

    # ---- NEES --------------------------------------------------------------------------------

    def nees_figure(self):
        states = int(self.f[f"layout/{self.flt}"].attrs["states"])
        nees = self.g["nees"][0]
        fig, ax = plt.subplots(2, 1, sharex=True, figsize=(8, 6.5))
        a = ax[0]
        self.mark(a, legend=True)
        lo, hi = chi2_band(states)
        a.semilogy(self.t, nees, lw=0.8, color="tab:blue", label="NEES")
        a.axhspan(lo, hi, color="tab:green", alpha=0.12, lw=0, label=f"χ²({states}) {BAND:.0%} band")
        fin = np.isfinite(nees)
        inside = np.mean((nees[fin] >= lo) & (nees[fin] <= hi)) if fin.any() else float("nan")
        a.set_title(f"full state: mean {np.nanmean(nees):.3g} (dof {states}), inside at {100.0 * inside:.3g} % "
                    "of epochs", fontsize=9)
        a.set_ylabel("NEES [-]")
        a.grid(True, alpha=0.3)
        a = ax[1]
        self.mark(a)
        sizes = {text(n): int(s) for n, s in zip(self.f[f"layout/{self.flt}/block"][()],
                                                 self.f[f"layout/{self.flt}/block_size"][()])}
        for b in self.g["nees_block"]:
            a.semilogy(self.t, self.g[f"nees_block/{b}"][0], lw=0.8, label=b)
        dof = sorted(set(sizes.values()))
        for d in dof:
            lo, hi = chi2_band(d)
            a.axhspan(lo, hi, color="tab:green", alpha=0.12, lw=0, label=f"χ²({d}) {BAND:.0%} band")
        a.set_ylabel("NEES per block [-]")
        a.set_xlabel("time [s]")
        a.grid(True, alpha=0.3)
        self.suptitle(fig, "NEES at every aiding epoch against the per-epoch χ² bands")
        top_legend(fig, [ax[0], ax[1]], ncol=6)
        self.save(fig, "nees")

    # ---- the truth ---------------------------------------------------------------------------

    def truth_figure(self):
        tg = self.g.get("truth")
        if tg is None:
            print(f"note: /timeseries/{self.flt}/truth missing: skipped")
            return
        lat, lon, h = tg["latitude"][0], tg["longitude"][0], tg["height"][0]
        vel, att = tg["velocity"][0], tg["attitude"][0] * RAD2DEG
        ok = np.isfinite(lat)
        a_e, f_e = 6378137.0, 1.0 / 298.257223563
        e2 = f_e * (2.0 - f_e)
        s0 = math.sin(lat[ok][0])
        m_r = a_e * (1.0 - e2) / (1.0 - e2 * s0 * s0) ** 1.5
        n_r = a_e / math.sqrt(1.0 - e2 * s0 * s0)
        north = (lat - lat[ok][0]) * m_r / 1000.0
        east = (lon - lon[ok][0]) * n_r * math.cos(lat[ok][0]) / 1000.0
        fig, ax = plt.subplots(2, 2, figsize=(10, 7.5))
        a = ax[0][0]
        a.plot(east, north, lw=1.2, color="k")
        a.plot(east[ok][0], north[ok][0], "o", color="tab:green", label="start")
        a.plot(east[ok][-1], north[ok][-1], "s", color="tab:red", label="end")
        a.set_xlabel("east [km]")
        a.set_ylabel("north [km]")
        span_e, span_n = np.nanmax(east) - np.nanmin(east), np.nanmax(north) - np.nanmin(north)
        to_scale = min(span_e, span_n) > 0.2 * max(span_e, span_n)
        if to_scale:
            a.set_aspect("equal", adjustable="datalim")
        a.set_title("ground track from the start" + ("" if to_scale else " (axes not to scale)"), fontsize=9)
        a.legend(fontsize=8)
        a.grid(True, alpha=0.3)
        a = ax[0][1]
        a.plot(self.t, h, lw=1.0, color="k")
        a.set_xlabel("time [s]")
        a.set_ylabel("height above the ellipsoid [m]")
        a.set_title("height", fontsize=9)
        a.grid(True, alpha=0.3)
        a = ax[1][0]
        for j, (name, c) in enumerate(zip(("roll", "pitch", "yaw"), ("tab:blue", "tab:orange", "tab:green"))):
            a.plot(self.t, att[:, j], lw=1.0, color=c, label=name)
        a.set_xlabel("time [s]")
        a.set_ylabel("attitude [deg]")
        a.set_title("3-2-1 Euler attitude of the IMU's axes", fontsize=9)
        a.legend(fontsize=8)
        a.grid(True, alpha=0.3)
        a = ax[1][1]
        a.plot(self.t, np.hypot(vel[:, 0], vel[:, 1]), lw=1.0, color="k", label="ground speed")
        a.plot(self.t, -vel[:, 2], lw=1.0, color="tab:purple", label="climb rate")
        a.set_xlabel("time [s]")
        a.set_ylabel("speed [m/s]")
        a.set_title("speed", fontsize=9)
        a.legend(fontsize=8)
        a.grid(True, alpha=0.3)
        self.suptitle(fig, "The true trajectory of the filter's IMU")
        fig.tight_layout()
        self.save(fig, "truth")

    def sensor_figure(self):
        tg, eg = self.g.get("truth"), self.g.get("estimate")
        if tg is None or eg is None:
            return
        blocks = [b for b in ("b_a", "b_g", "s_a", "s_g") if b in tg and b in eg]
        fig, ax = plt.subplots(len(blocks), 3, sharex=True, figsize=(11, 2.3 * len(blocks) + 0.8))
        for i, b in enumerate(blocks):
            scale, unit, title, axes = DISPLAY[b]
            if text(tg[b].attrs.get("units", "")) != FILE_UNITS[b]:
                raise SystemExit(f"{tg[b].name}: units '{text(tg[b].attrs.get('units'))}', expected '{FILE_UNITS[b]}'")
            tru, est = tg[b][0] * scale, eg[b][0] * scale
            sig3 = 3.0 * self.g[f"sigma/{b}"][0] * scale
            for j in range(3):
                a = ax[i][j]
                a.fill_between(self.t, est[:, j] - sig3[:, j], est[:, j] + sig3[:, j], color="tab:blue", alpha=0.15,
                               lw=0, label="estimate ± 3σ")
                a.plot(self.t, est[:, j], lw=0.9, color="tab:blue", label="estimate")
                a.plot(self.t, tru[:, j], lw=1.2, color="k", label="truth")
                # Fitted to the truth and the estimate (the start's σ band runs off the range).
                both = np.concatenate([tru[:, j], est[:, j]])
                both = both[np.isfinite(both)]
                if both.size:
                    c, r = 0.5 * (both.max() + both.min()), 0.5 * (both.max() - both.min())
                    r = max(r, float(np.nanpercentile(sig3[:, j], 50)), 1e-12)
                    a.set_ylim(c - 1.3 * r, c + 1.3 * r)
                a.set_title(f"{title.replace(' error', '')}, {axes[j]}", fontsize=9)
                if j == 0:
                    a.set_ylabel(f"[{unit}]")
                a.grid(True, alpha=0.3)
        for j in range(3):
            ax[-1][j].set_xlabel("time [s]")
        self.suptitle(fig, "IMU errors: the world's against the filter's estimate")
        top_legend(fig, [ax[0][0]])
        self.save(fig, "sensors")

    def draw(self):
        self.error_figures()
        self.innovation_figures()
        self.nees_figure()
        self.truth_figure()
        self.sensor_figure()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("rerun", help="rerun file (HDF5) from `navmc rerun`")
    ap.add_argument("-o", "--outdir", help="output directory (default <file stem>_plots/)")
    ap.add_argument("--filter", help="one filter (default: every filter of the run)")
    args = ap.parse_args()
    try:
        f = h5py.File(args.rerun, "r")
    except OSError as e:
        print(f"{args.rerun}: cannot open as HDF5: {e}", file=sys.stderr)
        return 2
    with f:
        series = text(f.attrs.get("series", ""))
        if series != "full_rate":
            print(f"{args.rerun}: not a rerun file (series '{series}'): make one with "
                  "`navmc rerun RESULTS.h5 --run K`, or plot a campaign with tools/plot_campaign.py", file=sys.stderr)
            return 2
        filters = text(f["layout"].attrs.get("filters", "")).split()
        if args.filter is not None:
            if args.filter not in filters:
                print(f"{args.rerun}: no filter '{args.filter}' (this run's: {', '.join(filters)})", file=sys.stderr)
                return 2
            filters = [args.filter]
        stem = os.path.splitext(args.rerun)[0]
        outdir = args.outdir or f"{stem}_plots"
        os.makedirs(outdir, exist_ok=True)
        written = []
        for flt in filters:
            p = RerunPlotter(f, flt, outdir)
            p.draw()
            written += p.written
        print(f"{len(written)} figures in {outdir}:")
        for w in written:
            print(f"  {os.path.basename(w)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
