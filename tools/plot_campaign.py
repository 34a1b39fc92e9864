#!/usr/bin/python3
"""Plot a campaign results file written by `navmc run CAMPAIGN.toml -o RESULTS.h5`.

Figures (PNG), for one filter (radar by default, or the loosely coupled EGI's own filter):

- <filter>_run<K>_<block>.png: one run's estimation error of each axis with its ±3σ from
  the filter's P, one figure per state block with a subplot per axis (the seed paper's
  Figs. 12-18). The run is the first one kept in /timeseries, or --run K.
- <filter>_mc_<block>.png: the Monte Carlo RMS error over the runs against the mean 3σ,
  per axis (from /stats).
- <filter>_anees.png, <filter>_anees_blocks.png: ANEES over time with its two-sided χ²
  bounds, for the full state and per block; <filter>_anis.png: ANIS per measurement type.
- <filter>_convergence_s_a.png, <filter>_convergence_s_g.png: histograms over the runs that
  ended ok of the scale-factor convergence times per axis, by covariance and by error; runs
  that never converged (NaN) are counted in the titles.

Displayed units: position m, velocity m/s, attitude deg, accelerometer bias µg, gyro bias
deg/h, scale factors ppm. A file without /stats (a killed campaign) or without kept time
series gets the figures it can; the others are skipped with a note. Rows past the root
attribute runs_committed (written after the last checkpoint of a killed file) are ignored.

    tools/plot_campaign.py results/paper_case.h5 [-o OUTDIR] [--run K] [--filter radar|egi]

OUTDIR defaults to <results stem>_plots/ next to the results file. Uses Debian's
python3-h5py, python3-numpy and python3-matplotlib (run with /usr/bin/python3).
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

RAD2DEG = 180.0 / math.pi
G0 = 9.80665  # [m/s2] standard gravity, for µg
BLOCKS = ("pos", "vel", "att", "b_a", "b_g", "s_a", "s_g")
# block -> (scale from the file's SI unit, displayed unit, title, axis names)
DISPLAY = {
    "pos": (1.0, "m", "Position error", ("N", "E", "D")),
    "vel": (1.0, "m/s", "Velocity error", ("N", "E", "D")),
    "att": (RAD2DEG, "deg", "Attitude error", ("N", "E", "D")),
    "b_a": (1.0 / (G0 * 1e-6), "µg", "Accelerometer bias error", ("x", "y", "z")),
    "b_g": (RAD2DEG * 3600.0, "deg/h", "Gyro bias error", ("x", "y", "z")),
    "s_a": (1e6, "ppm", "Accelerometer scale-factor error", ("x", "y", "z")),
    "s_g": (1e6, "ppm", "Gyro scale-factor error", ("x", "y", "z")),
}
FILE_UNITS = {"pos": "m", "vel": "m/s", "att": "rad", "b_a": "m/s2", "b_g": "rad/s", "s_a": "1", "s_g": "1"}
FILTER_TYPES = {"radar": ("egi_position", "egi_velocity", "egi_attitude"), "egi": ("gnss_position", "gnss_velocity")}
FILTER_TITLE = {"radar": "radar filter", "egi": "EGI filter (loosely coupled)"}
STATUS_NAME = {0: "ok", 1: "diverged", 2: "failed"}


class Plotter:
    def __init__(self, f, flt, outdir, label):
        self.f = f
        self.flt = flt
        self.outdir = outdir
        self.label = label  # campaign name for titles
        self.written = []
        self.n = int(f.attrs.get("runs_committed", f["runs/index"].shape[0] if "runs/index" in f else 0))

    def note(self, msg):
        print(f"note: {msg}")

    def save(self, fig, name):
        path = os.path.join(self.outdir, f"{self.flt}_{name}.png")
        fig.savefig(path, dpi=120)
        plt.close(fig)
        self.written.append(path)

    def check_units(self, ds, block):
        units = ds.attrs.get("units")
        if isinstance(units, bytes):
            units = units.decode()
        if units is not None and units != FILE_UNITS[block]:
            raise SystemExit(f"{ds.name}: units '{units}', expected '{FILE_UNITS[block]}' (cannot convert)")

    def suptitle(self, fig, text):
        fig.suptitle(f"{text}\n{self.label}, {FILTER_TITLE[self.flt]}", fontsize=10)

    # ---- one run ---------------------------------------------------------------------------

    def kept_rows(self):
        """(row, run index) of the /timeseries rows that belong to committed runs."""
        g = self.f.get(f"timeseries/{self.flt}")
        if g is None or "run" not in g:
            return []
        runs = g["run"][()]
        committed = set(self.f["runs/index"][: self.n].tolist()) if "runs/index" in self.f else set()
        return [(i, int(r)) for i, r in enumerate(runs) if int(r) in committed]

    def run_figures(self, run):
        rows = self.kept_rows()
        if not rows:
            self.note(f"no kept time series in /timeseries/{self.flt}: single-run figures skipped")
            return
        if run is None:
            row, run = rows[0]
        else:
            match = [i for i, r in rows if r == run]
            if not match:
                kept = [r for _, r in rows]
                shown = ", ".join(map(str, kept[:20])) + (", …" if len(kept) > 20 else "")
                raise SystemExit(f"run {run} has no kept time series in /timeseries/{self.flt} (kept: {shown})")
            row = match[0]
        g = self.f[f"timeseries/{self.flt}"]
        t = g["t_s"][()]
        status = ""
        idx = self.f["runs/index"][: self.n]
        where = np.flatnonzero(idx == run)
        if where.size and "runs/status" in self.f:
            code = int(self.f["runs/status"][where[0]])
            status = f" ({STATUS_NAME.get(code, code)}"
            if code != 0 and "runs/end_time_s" in self.f:
                status += f" at {self.f['runs/end_time_s'][where[0]]:.3g} s"
            status += ")"
        for b in BLOCKS:
            if f"error/{b}" not in g or f"sigma/{b}" not in g:
                self.note(f"/timeseries/{self.flt}/error|sigma/{b} missing: skipped")
                continue
            self.check_units(g[f"error/{b}"], b)
            scale, unit, title, axes = DISPLAY[b]
            err = g[f"error/{b}"][row] * scale
            sig3 = 3.0 * g[f"sigma/{b}"][row] * scale
            self.three_axes(t, [(err, "error", dict(color="tab:blue")),
                                (sig3, "±3σ (filter P)", dict(ls="--", color="r")),
                                (-sig3, None, dict(ls="--", color="r"))],
                            axes, unit, f"{title} and ±3σ, run {run}{status}", f"run{run}_{b}")

    def three_axes(self, t, curves, axes, unit, title, name):
        """One figure of three stacked axes; curves are (data (T, 3), label or None, style)."""
        fig, ax = plt.subplots(3, 1, sharex=True, figsize=(8, 7.5))
        for j in range(3):
            for data, label, style in curves:
                ax[j].plot(t, data[:, j], lw=1, label=label, **style)
            ax[j].set_ylabel(f"{axes[j]} [{unit}]")
            ax[j].grid(True, alpha=0.3)
        ax[0].legend(fontsize=8, loc="upper right")
        ax[-1].set_xlabel("time [s]")
        self.suptitle(fig, title)
        fig.tight_layout()
        self.save(fig, name)

    # ---- Monte Carlo statistics ------------------------------------------------------------

    def stats_group(self):
        g = self.f.get(f"stats/{self.flt}")
        if g is None:
            why = "no /stats (the campaign was killed or is still running)" if "stats" not in self.f \
                else f"no /stats/{self.flt}"
            self.note(f"{why}: RMS, ANEES and ANIS figures skipped")
        return g

    def mc_figures(self, g):
        t = g["t_s"][()]
        runs = g["runs"][()] if "runs" in g else None
        nruns = int(runs.max()) if runs is not None and runs.size else 0
        for b in BLOCKS:
            if f"rms/{b}" not in g or f"mean_3sigma/{b}" not in g:
                self.note(f"/stats/{self.flt}/rms|mean_3sigma/{b} missing: skipped")
                continue
            self.check_units(g[f"rms/{b}"], b)
            scale, unit, title, axes = DISPLAY[b]
            rms = g[f"rms/{b}"][()] * scale
            m3 = g[f"mean_3sigma/{b}"][()] * scale
            self.three_axes(t, [(rms, "Monte Carlo RMS error", dict(color="tab:blue")),
                                (m3, "mean 3σ (filter P)", dict(ls="--", color="r"))],
                            axes, unit, f"{title}: RMS over {nruns} runs vs mean 3σ", f"mc_{b}")

    @staticmethod
    def chi2_axes(a, t, grp, name):
        """Draws one ANEES/ANIS group; returns False if it holds no data."""
        avg, lo, hi = grp["average"][()], grp["lo"][()], grp["hi"][()]
        m = np.isfinite(avg)
        if not m.any():
            a.text(0.5, 0.5, "no data", transform=a.transAxes, ha="center", va="center")
            a.set_title(name, fontsize=9)
            return False
        sparse = m.sum() < 0.5 * m.size  # e.g. NIS of a type updated at few record epochs
        style = dict(marker=".", ms=3, lw=0.6) if sparse else dict(lw=1)
        a.plot(t[m], avg[m], color="tab:blue", label="average", **style)
        a.plot(t[m], lo[m], "k--", lw=0.8, label=f"{100 * grp.attrs.get('probability', np.nan):.0f} % bounds")
        a.plot(t[m], hi[m], "k--", lw=0.8)
        vals = np.concatenate([avg[m], lo[m], hi[m]])
        if np.all(vals > 0) and vals.max() / vals.min() > 20:
            a.set_yscale("log")
        frac = grp.attrs.get("fraction_inside", np.nan)
        tav = grp.attrs.get("time_average", np.nan)
        dof = grp.attrs.get("dof", "?")
        a.set_title(f"{name} (dof {dof}): mean {tav:.3g}, {100 * frac:.0f} % of epochs inside", fontsize=9)
        a.grid(True, which="both", alpha=0.3)
        return True

    def chi2_figures(self, g):
        t = g["t_s"][()]
        if "anees" in g:
            fig, a = plt.subplots(figsize=(8, 4.5))
            self.chi2_axes(a, t, g["anees"], "ANEES, full state")
            a.legend(fontsize=8)
            a.set_xlabel("time [s]")
            a.set_ylabel("ANEES [-]")
            self.suptitle(fig, "Average NEES over the runs")
            fig.tight_layout()
            self.save(fig, "anees")
        else:
            self.note(f"/stats/{self.flt}/anees missing: skipped")
        if "anees_block" in g:
            names = [b for b in BLOCKS if b in g["anees_block"]]
            fig, ax = plt.subplots(4, 2, sharex=True, figsize=(11, 10))
            flat = ax.ravel()
            for i, b in enumerate(names):
                self.chi2_axes(flat[i], t, g["anees_block"][b], f"{b}: {DISPLAY[b][2].replace(' error', '')}")
                flat[i].set_ylabel("ANEES [-]")
            for a in flat[len(names):]:
                a.set_visible(False)
            flat[0].legend(fontsize=7)
            for a in ax[-1]:
                a.set_xlabel("time [s]")
            ax[-2][1].xaxis.set_tick_params(labelbottom=True)
            ax[-2][1].set_xlabel("time [s]")
            self.suptitle(fig, "Average NEES per state block")
            fig.tight_layout()
            self.save(fig, "anees_blocks")
        else:
            self.note(f"/stats/{self.flt}/anees_block missing: skipped")
        if "anis" in g and len(g["anis"]):
            order = list(FILTER_TYPES.get(self.flt, ()))
            names = sorted(g["anis"].keys(), key=lambda k: (order.index(k) if k in order else len(order), k))
            fig, ax = plt.subplots(len(names), 1, sharex=True, figsize=(8, 2.8 * len(names) + 0.8), squeeze=False)
            for i, ty in enumerate(names):
                self.chi2_axes(ax[i][0], t, g["anis"][ty], ty)
                ax[i][0].set_ylabel("ANIS [-]")
            ax[0][0].legend(fontsize=8)
            ax[-1][0].set_xlabel("time [s]")
            self.suptitle(fig, "Average NIS per measurement type (at record epochs)")
            fig.tight_layout()
            self.save(fig, "anis")
        else:
            self.note(f"/stats/{self.flt}/anis missing: skipped")

    # ---- convergence -----------------------------------------------------------------------

    def convergence_figures(self):
        base = f"runs/{self.flt}/convergence"
        if base not in self.f:
            self.note(f"/{base} missing: convergence histograms skipped")
            return
        status = self.f["runs/status"][: self.n] if "runs/status" in self.f else np.zeros(self.n, np.uint8)
        ok = status == 0
        nok = int(ok.sum())
        if nok == 0:
            self.note("no run ended ok: convergence histograms skipped")
            return
        for blk, title in (("s_a", "Accelerometer scale factor"), ("s_g", "Gyro scale factor")):
            g = self.f.get(f"{base}/{blk}")
            if g is None or "by_covariance_s" not in g or "by_error_s" not in g:
                self.note(f"/{base}/{blk} incomplete: skipped")
                continue
            cov = g["by_covariance_s"][: self.n][ok]
            err = g["by_error_s"][: self.n][ok]
            both = np.concatenate([cov[np.isfinite(cov)], err[np.isfinite(err)]])
            edges = np.histogram_bin_edges(both, bins=min(40, max(10, int(2 * math.sqrt(nok))))) \
                if both.size else None
            fig, ax = plt.subplots(3, 1, sharex=True, figsize=(8, 7.5))
            for j, axis in enumerate("xyz"):
                a = ax[j]
                c, e = cov[:, j], err[:, j]
                if edges is not None:
                    a.hist(c[np.isfinite(c)], bins=edges, histtype="stepfilled", alpha=0.45, color="tab:blue",
                           label="by covariance (3σ ≤ threshold)")
                    a.hist(e[np.isfinite(e)], bins=edges, histtype="step", lw=1.5, color="tab:red",
                           label="by error (|e| ≤ threshold and ≤ 3σ)")
                a.set_title(f"{axis}: never converged: by covariance {int(np.sum(~np.isfinite(c)))}/{nok}, "
                            f"by error {int(np.sum(~np.isfinite(e)))}/{nok}", fontsize=9)
                a.set_ylabel("runs")
                a.grid(True, alpha=0.3)
            if edges is not None:
                ax[0].legend(fontsize=8)
            else:
                ax[1].text(0.5, 0.5, "no run converged on any axis", transform=ax[1].transAxes,
                           ha="center", va="center")
            ax[-1].set_xlabel("convergence time [s]")
            excluded = self.n - nok
            extra = f", {excluded} run{'s' if excluded > 1 else ''} not ok excluded" if excluded else ""
            self.suptitle(fig, f"{title} convergence times over {nok} runs{extra}")
            fig.tight_layout()
            self.save(fig, f"convergence_{blk}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("results", help="campaign results file (HDF5) from `navmc run`")
    ap.add_argument("-o", "--outdir", help="output folder (default: <stem>_plots/ next to the results file)")
    ap.add_argument("--run", type=int, help="run index for the single-run figures (default: the first kept)")
    ap.add_argument("--filter", choices=("radar", "egi"), default="radar", help="which filter (default radar)")
    args = ap.parse_args()
    if args.run is not None and args.run < 0:
        ap.error("--run must be >= 0")
    outdir = args.outdir or os.path.join(os.path.dirname(os.path.abspath(args.results)),
                                         os.path.splitext(os.path.basename(args.results))[0] + "_plots")
    try:
        f = h5py.File(args.results, "r")
    except OSError as e:
        print(f"{args.results}: cannot open as HDF5: {e}", file=sys.stderr)
        return 1
    with f:
        fmt = f.attrs.get("format")
        if fmt != "navmc-results 1":
            print(f"{args.results}: not a navmc campaign results file (format {fmt!r})", file=sys.stderr)
            return 1
        if f"runs/{args.filter}" not in f and f"timeseries/{args.filter}" not in f:
            have = [k for k in ("radar", "egi") if f"runs/{k}" in f]
            hint = " (the egi filter exists only with sensors.egi.mode = loosely_coupled)" if args.filter == "egi" else ""
            print(f"{args.results}: no {args.filter} filter in this file{hint}; filters: {', '.join(have)}",
                  file=sys.stderr)
            return 1
        status = f.attrs.get("status", "?")
        label = f"{f.attrs.get('campaign_name', '?')} [{status}, {int(f.attrs.get('runs_committed', 0))} runs]"
        os.makedirs(outdir, exist_ok=True)
        p = Plotter(f, args.filter, outdir, label)
        try:
            p.run_figures(args.run)
        except SystemExit as e:
            print(f"{args.results}: {e}", file=sys.stderr)
            return 1
        g = p.stats_group()
        if g is not None:
            p.mc_figures(g)
            p.chi2_figures(g)
        p.convergence_figures()
    print(f"wrote {len(p.written)} PNG(s) to {outdir}:")
    for path in p.written:
        print(f"  {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
