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
  that never converged (NaN) are counted in the titles. With analysis.attitude_converged_deg,
  <filter>_convergence_att.png: the alignment's times per attitude axis (north tilt, east tilt,
  heading) the same way.

Displayed units: position m, velocity m/s, attitude deg, accelerometer bias µg, gyro bias
deg/h, scale factors ppm. A file without /stats (a killed campaign) or without kept time
series gets the figures it can; the others are skipped with a note. Rows past the root
attribute runs_committed (written after the last checkpoint of a killed file) are ignored.

    tools/plot_campaign.py results/paper_case.h5 [-o OUTDIR] [--run K] [--filter radar|egi] [--by GROUPING]

With --by GROUPING (a declared grouping, /groups/GROUPING), the figures of its groups instead,
<filter>_by_<grouping>_*.png (the grouping's name with every character other than letters, digits,
_ and - replaced by _), with each group's label and run counts:

- ..._mc_<block>.png: RMS (solid) and mean 3σ (dashed) histories per axis, one colour per group;
  with more than 8 groups, small multiples of the root sum square over the axes, one panel per
  group (laid out over the two dimensions for the cells of a 2-D grid).
- ..._anees.png: ANEES of the full state per group with its own χ² bounds (its own N).
- ..._anees_summary.png: time-averaged ANEES / dof, full state and per block, for every group.
- ..._rms_runs.png: per-run RMS of each block by group (/runs/<filter>/rms, ok runs only): points,
  a median, and a box of quartiles for groups of 10 or more runs.
- ..._heatmap.png (the cells of a 2-D grid only): ANEES time average and the median per-run
  position, velocity and attitude RMS over the grid's two dimensions.

With --by a dispersed target the campaign did not declare (/runs/params/<target>, or target[i] for
one component of a vector), the runs are grouped after the fact: one group per value for a preset
(choice), a grid or at most 4 distinct values, else 4 equal-count bins of the values (quantile edges
as `navmc summarize --by`, which bins only targets of more than 12 distinct values; labelled by
their ranges, the unit in the axis label, a time target in UTC). Such a group has per-run metrics
only (no per-epoch χ² statistics: declare analysis.group_by for those), so only these are drawn,
titled "grouped post hoc":

- ..._rms_runs.png: as above.
- ..._nees_runs.png: the per-run mean NEES over the record epochs divided by its dof (the layout's
  n, or the block's size), full state and per block, by group (ok runs only), against 1, the
  value of a consistent filter; no χ² bounds (a run's epochs are correlated).

A name that is neither a grouping of the file nor a dispersed target exits with status 2, naming
both.

OUTDIR defaults to <results stem>_plots/ next to the results file. Uses Debian's
python3-h5py, python3-numpy and python3-matplotlib (run with /usr/bin/python3).
"""
import argparse
import datetime
import math
import os
import re
import sys
import textwrap

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter  # noqa: E402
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
        blocks = [("s_a", "Accelerometer scale factor", "xyz"), ("s_g", "Gyro scale factor", "xyz")]
        if f"{base}/att" in self.f:  # analysis.attitude_converged_deg: the alignment's times
            blocks.append(("att", "Attitude (alignment)", ("north tilt", "east tilt", "heading")))
        for blk, title, axes in blocks:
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
            for j, axis in enumerate(axes):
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


# ---- groups (--by GROUPING) ----------------------------------------------------------------

MAX_OVERLAY = 8  # groups drawn together on one axes; more get small multiples (and heat maps)
MIN_BOX = 10  # ok runs a group needs for a box of quartiles; fewer are shown as points and a median


def text_attr(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def slug(name):
    """A file-name fragment for a grouping name (`sensors.radar_imu.grade` -> sensors_radar_imu_grade)."""
    return re.sub(r"[^A-Za-z0-9_-]+", "_", name).strip("_") or "group"


def split_cell_label(label):
    """'a = 1, b = [1, 2]' -> [('a', '1'), ('b', '[1, 2]')]; [] if the label is not of that form."""
    out = []
    for part in re.split(r", (?=[^,=\[\]]+ = )", label):
        key, sep, value = part.partition(" = ")
        if not sep:
            return []
        out.append((key.strip(), value.strip()))
    return out


def as_number(text):
    try:
        return float(text)
    except ValueError:
        return None


def log_if_wide(a, arrays, ratio=20.0):
    """Log y scale when the positive finite values span more than `ratio`."""
    vals = np.concatenate([np.ravel(x) for x in arrays]) if arrays else np.array([])
    vals = vals[np.isfinite(vals) & (vals > 0)]
    if vals.size and vals.max() / vals.min() > ratio:
        a.set_yscale("log")
        a.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        if vals.max() / vals.min() < 100:  # less than two decades: label 2 and 5 too
            a.yaxis.set_minor_formatter(FuncFormatter(lambda v, _: f"{v:g}" if str(f"{v:.0e}")[0] in "25" else ""))
        return True
    return False


def fitted_unit(block, values):
    """(factor, unit) for values already in DISPLAY's unit: cm and cm/s where they are small (as navmc summarize)."""
    unit = DISPLAY[block][1]
    vals = np.concatenate([np.ravel(v) for v in values]) if values else np.array([])
    vals = np.abs(vals[np.isfinite(vals)])
    if vals.size:
        if block == "pos" and vals.max() < 1.0:
            return 100.0, "cm"
        if block == "vel" and vals.max() < 0.1:
            return 100.0, "cm/s"
    return 1.0, unit


def counts_text(ok, diverged, failed):
    parts = [f"{ok} ok"]
    if diverged:
        parts.append(f"{diverged} diverged")
    if failed:
        parts.append(f"{failed} failed")
    return ", ".join(parts)



def chi2_overlay(a, entries, what, widths=None):
    """ANEES/ANIS of several sources on one axes, each with its χ² bounds: one shaded band when the
    bounds are the same (same N), else dashed bounds in each source's colour. entries are (colour,
    label, t, h5 group with average/lo/hi), widths their line widths (default 1.2); returns the
    legend handles."""
    bounds = [(g["lo"][()], g["hi"][()]) for _, _, _, g in entries]
    same = all(np.array_equal(lo, bounds[0][0], equal_nan=True) and np.array_equal(hi, bounds[0][1], equal_nan=True)
               for lo, hi in bounds)
    prob = entries[0][3].attrs.get("probability", np.nan) if entries else np.nan
    handles, arrays = [], []
    widths = widths or [1.2] * len(entries)
    for (colour, label, t, g), (lo, hi), lw in zip(entries, bounds, widths):
        avg = g["average"][()]
        m = np.isfinite(avg)
        arrays += [avg[m], lo[m], hi[m]]
        if not same:
            a.plot(t[m], lo[m], color=colour, lw=0.8, ls="--")
            a.plot(t[m], hi[m], color=colour, lw=0.8, ls="--")
        sparse = m.sum() < 0.5 * m.size  # e.g. NIS of a type updated at few record epochs
        style = dict(marker=".", ms=2 + 2 * lw, lw=0.6) if sparse else dict(lw=lw)
        a.plot(t[m], avg[m], color=colour, **style)
        handles.append(Line2D([], [], color=colour, lw=2,
                              label=f"{label}: mean {g.attrs.get('time_average', np.nan):.3g}, "
                                    f"{100 * g.attrs.get('fraction_inside', np.nan):.0f} % inside"))
    if entries and same:
        t = entries[0][2]
        m = np.isfinite(bounds[0][0])
        a.fill_between(t[m], bounds[0][0][m], bounds[0][1][m], color="0.5", alpha=0.25, lw=0)
        handles.append(Patch(color="0.5", alpha=0.4, label=f"{100 * prob:.0f} % χ² bounds (the same N in every {what})"))
    elif entries:
        handles.append(Line2D([], [], color="k", lw=0.8, ls="--", label=f"{100 * prob:.0f} % χ² bounds of each {what}'s N"))
    log_if_wide(a, arrays)
    a.grid(True, which="both", alpha=0.3)
    return handles


def strip_plot(a, per, colours, rng):
    """Per-run values of several sources side by side at x = 0, 1, ...: jittered points, a median bar,
    and a box of quartiles with 5-95 % whiskers where a source has MIN_BOX values or more."""
    boxed = [k for k in range(len(per)) if per[k].size >= MIN_BOX]
    if boxed:
        a.boxplot([per[k] for k in boxed], positions=boxed, widths=0.6, showfliers=False,
                  medianprops=dict(color="k"), whis=(5, 95))
    for k in range(len(per)):
        if per[k].size:
            x = k + rng.uniform(-0.18, 0.18, per[k].size)
            a.plot(x, per[k], ".", color=colours[k], ms=4, alpha=0.8)
            if per[k].size < MIN_BOX:
                a.plot([k - 0.25, k + 0.25], [np.median(per[k])] * 2, color="k", lw=1.2)
        else:
            a.text(k, 0.5, "no ok run", transform=a.get_xaxis_transform(), rotation=90, ha="center",
                   va="center", fontsize=7, color="0.4")
    a.set_xlim(-0.6, len(per) - 0.4)


def group_colours(ng, ordered):
    """One colour per group: a sequential map for ordered groups (values, bins) or many, else tab10."""
    if ordered or ng > 10:
        cmap = plt.get_cmap("viridis")
        return [cmap(0.88 * k / max(1, ng - 1)) for k in range(ng)]
    cmap = plt.get_cmap("tab10")
    return [cmap(k) for k in range(ng)]


class GroupPlotter(Plotter):
    """Figures of one declared grouping (/groups/<grouping>): one colour per group."""

    def __init__(self, f, flt, outdir, label, grouping):
        super().__init__(f, flt, outdir, label)
        self.grouping = grouping
        self.g = f[f"groups/{grouping}"]
        self.method = text_attr(self.g.attrs.get("method", ""))
        unit = text_attr(self.g.attrs.get("unit", ""))
        self.labels = [str(x) for x in self.g["label"].asstr()[()]]
        self.ng = len(self.labels)
        zeros = np.zeros(self.ng, np.int64)
        self.ok = self.g["runs_ok"][()] if "runs_ok" in self.g else zeros
        self.div = self.g["runs_diverged"][()] if "runs_diverged" in self.g else zeros
        self.fail = self.g["runs_failed"][()] if "runs_failed" in self.g else zeros
        self.counts = [counts_text(int(self.ok[k]), int(self.div[k]), int(self.fail[k])) for k in range(self.ng)]
        # Short labels: a cell's values without the key names (named once, in the axis title).
        pairs = [split_cell_label(s) for s in self.labels] if self.method == "cell" else []
        keys = [k for k, _ in pairs[0]] if pairs and pairs[0] else []
        if keys and all([k for k, _ in p] == keys for p in pairs):
            self.short = [", ".join(v for _, v in p) for p in pairs]
            self.what = ", ".join(keys)
        else:
            self.short = list(self.labels)
            keys = []
            self.what = grouping + (f" [{unit}]" if unit else "")
        self.grid = self.decode_grid(keys, pairs)
        self.colours = group_colours(self.ng, self.method in ("grid_values", "quantile_bins"))
        self.source = f"/runs/group/{grouping}"  # where the runs' groups come from

    @staticmethod
    def decode_grid(keys, pairs):
        """A cell grouping of a 2-D grid: (names, values per dimension, (column, row) of each group)."""
        if len(keys) != 2:
            return None
        values = [[], []]
        for p in pairs:
            for i in range(2):
                if p[i][1] not in values[i]:
                    values[i].append(p[i][1])
        for i in range(2):
            nums = [as_number(v) for v in values[i]]
            if all(x is not None for x in nums):
                values[i] = [v for _, v in sorted(zip(nums, values[i]))]
        pos = [(values[0].index(p[0][1]), values[1].index(p[1][1])) for p in pairs]
        if len(set(pos)) != len(pos) or len(pos) != len(values[0]) * len(values[1]):
            return None
        return keys, values, pos

    def save(self, fig, name):
        super().save(fig, f"by_{slug(self.grouping)}_{name}")

    def suptitle(self, fig, text):
        fig.suptitle(f"{text}\n{self.label}, {FILTER_TITLE[self.flt]}, by {self.what}", fontsize=10)

    def stats(self, k):
        return self.g.get(f"{k}/{self.flt}")

    def group_handles(self):
        return [Line2D([], [], color=self.colours[k], lw=2, label=f"{self.short[k]} ({self.counts[k]})")
                for k in range(self.ng)]

    def panels(self):
        """Small multiples: (figure, axes of each group, axes left unused) in grid order for a 2-D cell grid."""
        if self.grid:
            names, values, pos = self.grid
            ncol, nrow = len(values[0]), len(values[1])
        else:
            ncol = math.ceil(math.sqrt(self.ng))
            nrow = math.ceil(self.ng / ncol)
        width, height = 2.3 * ncol + 1.3, 1.9 * nrow + 1.6
        fig, ax = plt.subplots(nrow, ncol, sharex=True, sharey=True, squeeze=False, figsize=(width, height))
        # Fixed margins [in] (tight_layout is slow on many log axes): row names and y labels on the
        # left, two title lines and the column names on top, the x labels and the legend below.
        fig.subplots_adjust(left=1.15 / width, right=1 - 0.15 / width, top=1 - 0.85 / height,
                            bottom=0.8 / height, wspace=0.12, hspace=0.22)
        if self.grid:
            per = [ax[r][c] for c, r in pos]
            for c in range(ncol):
                ax[0][c].set_title(f"{names[0]} = {values[0][c]}", fontsize=8)
            for r in range(nrow):
                ax[r][0].annotate(f"{names[1]} = {values[1][r]}", xy=(-0.42, 0.5), xycoords="axes fraction",
                                  rotation=90, ha="center", va="center", fontsize=8)
        else:
            per = [ax.ravel()[k] for k in range(self.ng)]
            for k in range(self.ng):
                per[k].set_title(self.short[k], fontsize=8)
        unused = [a for a in ax.ravel() if not any(a is p for p in per)]
        for a in unused:
            a.set_visible(False)
        for k, a in enumerate(per):
            a.text(0.97, 0.95, self.counts[k], transform=a.transAxes, ha="right", va="top", fontsize=7,
                   bbox=dict(fc="white", ec="none", alpha=0.7, pad=1))
            a.grid(True, alpha=0.3)  # major lines only: minor ones in every panel of a log scale clutter it
            a.tick_params(which="both", labelsize=7)
        return fig, ax, per

    # RMS and mean 3σ histories per group

    def mc_by(self):
        for b in BLOCKS:
            series = []
            for k in range(self.ng):
                s = self.stats(k)
                if s is None or f"rms/{b}" not in s or f"mean_3sigma/{b}" not in s:
                    series.append(None)
                    continue
                self.check_units(s[f"rms/{b}"], b)
                scale = DISPLAY[b][0]
                series.append((s["t_s"][()], s[f"rms/{b}"][()] * scale, s[f"mean_3sigma/{b}"][()] * scale))
            if all(x is None for x in series):
                self.note(f"/groups/{self.grouping}/*/{self.flt}/rms/{b} missing: skipped")
                continue
            scale, unit, title, axes = DISPLAY[b]
            if self.ng <= MAX_OVERLAY:
                fig, ax = plt.subplots(3, 1, sharex=True, figsize=(10, 7.5))
                for j in range(3):
                    for k, x in enumerate(series):
                        if x is not None:
                            ax[j].plot(x[0], x[1][:, j], color=self.colours[k], lw=1.2)
                            ax[j].plot(x[0], x[2][:, j], color=self.colours[k], lw=1.0, ls="--")
                    log_if_wide(ax[j], [x[1][:, j] for x in series if x] + [x[2][:, j] for x in series if x])
                    ax[j].set_ylabel(f"{axes[j]} [{unit}]")
                    ax[j].grid(True, which="both", alpha=0.3)
                ax[-1].set_xlabel("time [s]")
                styles = [Line2D([], [], color="k", lw=1.2, label="Monte Carlo RMS error"),
                          Line2D([], [], color="k", lw=1.0, ls="--", label="mean 3σ (filter P)")]
                fig.legend(handles=self.group_handles() + styles, loc="center right", fontsize=8,
                           title=self.what, title_fontsize=8)
                self.suptitle(fig, f"{title}: RMS over each group's ok runs vs mean 3σ")
                fig.tight_layout(rect=(0, 0, 0.74, 1))
            else:
                fig, ax, per = self.panels()
                for k, (a, x) in enumerate(zip(per, series)):
                    if x is None or not np.isfinite(x[1]).any():
                        a.text(0.5, 0.5, "no ok run", transform=a.transAxes, ha="center", va="center", fontsize=8)
                        continue
                    a.plot(x[0], np.sqrt(np.sum(x[1] ** 2, axis=1)), color="tab:blue", lw=1)
                    a.plot(x[0], np.sqrt(np.sum(x[2] ** 2, axis=1)), color="r", lw=1, ls="--")
                log_if_wide(per[0], [np.sqrt(np.sum(x[i] ** 2, axis=1)) for x in series if x for i in (1, 2)])
                for a in ax[:, 0]:
                    a.set_ylabel(f"[{unit}]", fontsize=8)
                for a in ax[-1, :]:
                    a.set_xlabel("time [s]", fontsize=8)
                fig.legend(handles=[Line2D([], [], color="tab:blue", lw=1, label="Monte Carlo RMS error"),
                                    Line2D([], [], color="r", lw=1, ls="--", label="mean 3σ (filter P)")],
                           loc="lower center", ncol=2, fontsize=8)
                self.suptitle(fig, f"{title}, root sum square of the {'/'.join(axes)} axes: "
                                   f"RMS over each group's ok runs vs mean 3σ")
            self.save(fig, f"mc_{b}")

    # ANEES per group with its own bounds

    def anees_by(self):
        have = [(k, self.stats(k)) for k in range(self.ng)]
        have = [(k, s) for k, s in have if s is not None and "anees" in s]
        if not have:
            self.note(f"/groups/{self.grouping}/*/{self.flt}/anees missing: skipped")
            return
        prob = have[0][1]["anees"].attrs.get("probability", np.nan)
        dof = have[0][1]["anees"].attrs.get("dof", "?")
        if self.ng <= MAX_OVERLAY:
            fig, a = plt.subplots(figsize=(10, 5))
            handles = chi2_overlay(a, [(self.colours[k], f"{self.short[k]} ({self.counts[k]})", s["t_s"][()], s["anees"])
                                       for k, s in have], "group")
            a.set_xlabel("time [s]")
            a.set_ylabel("ANEES [-]")
            a.legend(handles=handles, fontsize=8, loc="center left", bbox_to_anchor=(1.01, 0.5),
                     title=self.what, title_fontsize=8)
            self.suptitle(fig, f"Average NEES over each group's ok runs, full state (dof {dof})")
            fig.tight_layout()
        else:
            fig, ax, per = self.panels()
            arrays = []
            for k, a in enumerate(per):
                s = self.stats(k)
                avg = s["anees/average"][()] if s is not None and "anees" in s else None
                if avg is None or not np.isfinite(avg).any():
                    a.text(0.5, 0.5, "no ok run", transform=a.transAxes, ha="center", va="center", fontsize=8)
                    continue
                t, lo, hi = s["t_s"][()], s["anees/lo"][()], s["anees/hi"][()]
                m = np.isfinite(avg)
                a.fill_between(t[m], lo[m], hi[m], color="0.5", alpha=0.3, lw=0)
                a.plot(t[m], avg[m], color="tab:blue", lw=0.9)
                arrays += [avg[m], lo[m], hi[m]]
                at = s["anees"].attrs
                a.text(0.03, 0.95, f"mean {at.get('time_average', np.nan):.3g}, "
                                   f"{100 * at.get('fraction_inside', np.nan):.0f} % inside",
                       transform=a.transAxes, fontsize=7, va="top", bbox=dict(fc="white", ec="none", alpha=0.7, pad=1))
            top = max(float(np.nanmax(x)) for x in arrays) if arrays else 1.0
            if log_if_wide(per[0], arrays):
                per[0].set_ylim(top=top * 2.5)
            else:
                per[0].set_ylim(0, top * 1.3)
            for a in ax[:, 0]:
                a.set_ylabel("ANEES [-]", fontsize=8)
            for a in ax[-1, :]:
                a.set_xlabel("time [s]", fontsize=8)
            fig.legend(handles=[Line2D([], [], color="tab:blue", lw=1, label="ANEES"),
                                Patch(color="0.5", alpha=0.4, label=f"{100 * prob:.0f} % χ² bounds of the group's N")],
                       loc="lower center", ncol=2, fontsize=8)
            self.suptitle(fig, f"Average NEES over each group's ok runs, full state (dof {dof})")
        self.save(fig, "anees")

    def anees_summary_by(self):
        """Time-averaged ANEES / dof of the full state and of each block, groups × blocks."""
        rows = ["full state"] + [b for b in BLOCKS]
        val = np.full((len(rows), self.ng), np.nan)
        for k in range(self.ng):
            s = self.stats(k)
            if s is None:
                continue
            for i, r in enumerate(rows):
                path = "anees" if i == 0 else f"anees_block/{r}"
                if path in s:
                    at = s[path].attrs
                    val[i, k] = at.get("time_average", np.nan) / float(at.get("dof", np.nan))
        if not np.isfinite(val).any():
            self.note(f"/groups/{self.grouping}/*/{self.flt}/anees* missing: ANEES summary skipped")
            return
        lv = np.log10(val)
        span = max(0.5, float(np.nanmax(np.abs(lv))))
        fig, a = plt.subplots(figsize=(max(7.0, 0.62 * self.ng + 3.2), 4.6))
        im = a.imshow(np.ma.masked_invalid(lv), cmap="RdBu_r", vmin=-span, vmax=span, aspect="auto")
        a.set_facecolor("0.85")
        for i in range(len(rows)):
            for k in range(self.ng):
                v = val[i, k]
                a.text(k, i, f"{v:.2g}" if np.isfinite(v) else "–", ha="center", va="center", fontsize=7,
                       color="white" if np.isfinite(v) and abs(lv[i, k]) > 0.6 * span else "black")
        a.set_yticks(range(len(rows)), [r if i == 0 else f"{r}" for i, r in enumerate(rows)], fontsize=8)
        a.set_xticks(range(self.ng), [f"{self.short[k]}\n{int(self.ok[k])} ok" for k in range(self.ng)],
                     fontsize=7, rotation=0 if self.ng <= 6 else 90)
        a.set_xlabel(self.what, fontsize=9)
        cb = fig.colorbar(im, ax=a)
        ticks = [x for x in (0.01, 0.03, 0.1, 0.3, 1, 3, 10, 30, 100) if abs(math.log10(x)) <= span + 1e-9]
        cb.set_ticks([math.log10(x) for x in ticks], labels=[f"{x:g}" for x in ticks])
        cb.set_label("time-averaged ANEES / dof\n(1 consistent, > 1 optimistic, < 1 pessimistic)", fontsize=8)
        self.suptitle(fig, "Time-averaged ANEES over the record epochs, divided by its dof")
        fig.tight_layout()
        self.save(fig, "anees_summary")

    # per-run metrics by group

    def run_groups(self):
        """The group of each committed run (/runs/group/<grouping>), or None."""
        path = f"runs/group/{self.grouping}"
        return self.f[path][: self.n] if path in self.f else None

    def per_run(self, b, metric="rms"):
        """Per-run values of /runs/<filter>/<metric>/<b> (in the file's unit) of each group's ok runs, or
        None; the per-run RMS by default, metric "nees_block_mean" for a block's mean NEES, and b None
        for a full-state metric (/runs/<filter>/nees_mean)."""
        path = f"runs/{self.flt}/{metric}" + (f"/{b}" if b else "")
        grp = self.run_groups()
        if path not in self.f or grp is None:
            return None
        if metric == "rms":
            self.check_units(self.f[path], b)
        status = self.f["runs/status"][: self.n] if "runs/status" in self.f else np.zeros(self.n, np.uint8)
        v = self.f[path][: self.n]
        return [v[(grp == k) & (status == 0)] for k in range(self.ng)]

    def strip_figure(self, panels, title, note, name, ref=None, log=False):
        """Per-run values by group, one panel each (title, per-group values, y label): a 4 × 2 grid, or a
        column of panels as wide as the groups need when there are more than MAX_OVERLAY; ref (value,
        label) draws a reference line in every panel; log: a log y scale (else where the values are wide)."""
        many = self.ng > MAX_OVERLAY
        if many:
            fig, ax = plt.subplots(len(panels), 1, sharex=True,
                                   figsize=(max(10.0, 0.42 * self.ng + 2.5), 2.0 * len(panels) + 1.8))
        else:
            fig, ax = plt.subplots(4, 2, figsize=(11, 11))
        flat = np.ravel(ax)
        rng = np.random.default_rng(0)  # jitter of the points only
        for i, (head, per, ylabel) in enumerate(panels):
            a = flat[i]
            strip_plot(a, per, self.colours, rng)
            if ref is not None:
                a.axhline(ref[0], color="r", lw=1, ls="--", label=ref[1])
            if log and log_if_wide(a, per + ([np.array([ref[0]])] if ref is not None else []), ratio=1.0):
                lo, hi = a.get_ylim()  # ticks at 1, 2, 5 × 10^k or closer as the span allows (1/2 and 2 alike)
                span = hi / lo
                subs = (1.0,) if span > 100 else (1.0, 2.0, 5.0) if span > 10 else (1.0, 1.5, 2.0, 3.0, 5.0, 7.0)
                a.yaxis.set_major_locator(LogLocator(subs=subs))
                a.yaxis.set_minor_formatter(NullFormatter())
            elif not log:
                log_if_wide(a, per)
            a.set_xlim(-0.6, self.ng - 0.4)
            last = i == len(panels) - 1 or (not many and i == len(panels) - 2)
            a.set_xticks(range(self.ng), self.short if last else [""] * self.ng,
                         rotation=0 if self.ng <= 5 else 90, fontsize=7)
            a.set_title(head, fontsize=9)
            a.set_ylabel(ylabel)
            a.grid(True, which="both", axis="y", alpha=0.3)
        for a in flat[len(panels):]:
            a.set_visible(False)
        if ref is not None:
            flat[0].legend(fontsize=8, loc="best")
        flat[len(panels) - 1].set_xlabel(self.what, fontsize=8)
        if not many:
            flat[len(panels) - 2].set_xlabel(self.what, fontsize=8)
        counts = ", ".join(f"{self.short[k]}: {self.counts[k]}" for k in range(self.ng)).replace("\n", " ") \
            if self.ng <= 6 else f"{int(self.ok.sum())} ok runs in {self.ng} groups"
        counts = textwrap.fill(counts, width=int(14 * fig.get_figwidth()), break_long_words=False)
        note = f"boxes: quartiles, whiskers 5-95 % (groups of ≥ {MIN_BOX} ok runs); dots: runs; bar: median{note}"
        fig.text(0.5, 0.005, f"{note}\n{counts}", ha="center", va="bottom", fontsize=8)
        self.suptitle(fig, title)
        fig.tight_layout(rect=self.strip_rect(fig, note.count("\n") + counts.count("\n") + 2))
        self.save(fig, name)

    def strip_rect(self, fig, lines):
        """The part of a strip figure left to the panels, above a footnote of that many lines."""
        return (0, 0.02 * lines, 1, 1)

    def rms_runs_by(self):
        data = {b: self.per_run(b) for b in BLOCKS}
        data = {b: x for b, x in data.items() if x is not None}
        if not data:
            self.note(f"/runs/{self.flt}/rms or {self.source} missing: per-run RMS figure skipped")
            return
        panels = []
        for b, per in data.items():
            scale, unit = fitted_unit(b, [x * DISPLAY[b][0] for x in per])
            panels.append((f"{b}: {DISPLAY[b][2].replace(' error', '')}", [x * DISPLAY[b][0] * scale for x in per],
                           f"RMS [{unit}]"))
        self.strip_figure(panels, "Per-run RMS error of each block (RMS over the record epochs of the 3-D error), ok runs",
                          "", "rms_runs")

    def nees_runs_by(self):
        """Per-run mean NEES (over the record epochs) / dof, full state and per block: 1 if the filter's P
        is consistent with its errors (a mean of χ²(dof) values has expectation dof)."""
        layout = self.f.get(f"layout/{self.flt}")
        dof = {}
        if layout is not None and "block" in layout and "block_size" in layout:
            dof = dict(zip(layout["block"].asstr()[()], (int(x) for x in layout["block_size"][()])))
        states = int(layout.attrs.get("states", 0)) if layout is not None else 0
        panels = []
        for b in (None,) + BLOCKS:
            per = self.per_run(b, "nees_mean" if b is None else "nees_block_mean")
            n = states if b is None else dof.get(b, 0)
            if per is None or n <= 0:
                continue
            head = f"full state (dof {n})" if b is None else f"{b}: {DISPLAY[b][2].replace(' error', '')} (dof {n})"
            panels.append((head, [x / n for x in per], "mean NEES / dof [-]"))
        if not panels:
            self.note(f"/runs/{self.flt}/nees_mean, /layout/{self.flt} or {self.source} missing: per-run NEES figure skipped")
            return
        self.strip_figure(panels, "Per-run mean NEES over the record epochs, divided by its dof, ok runs",
                          "\nmean NEES / dof: 1 consistent, > 1 optimistic, < 1 pessimistic "
                          "(no χ² bounds are drawn: the epochs of a run are correlated)",
                          "nees_runs", ref=(1.0, "1: consistent (mean NEES = dof)"), log=True)

    # heat maps over a 2-D grid

    def heatmap_by(self):
        if not self.grid:
            if self.method == "cell":
                self.note(f"{self.grouping}: not a 2-D grid: heat map skipped")
            return
        names, values, pos = self.grid
        ncol, nrow = len(values[0]), len(values[1])

        def grid_of(v):
            out = np.full((nrow, ncol), np.nan)
            for k, (c, r) in enumerate(pos):
                out[r, c] = v[k]
            return out

        anees = []
        for k in range(self.ng):
            s = self.stats(k)
            anees.append(s["anees"].attrs.get("time_average", np.nan) if s is not None and "anees" in s else np.nan)
        dof = next((float(self.stats(k)["anees"].attrs.get("dof")) for k in range(self.ng)
                    if self.stats(k) is not None and "anees" in self.stats(k)), np.nan)
        panels = [("ANEES time average, full state", np.array(anees), "", "anees")]
        for b in ("pos", "vel", "att"):
            per = self.per_run(b)
            if per is None:
                continue
            med = np.array([np.median(x) if x.size else np.nan for x in per]) * DISPLAY[b][0]
            scale, unit = fitted_unit(b, [med])
            med = med * scale
            panels.append((f"median per-run RMS, {b} [{unit}]", med, unit, b))
        fig, ax = plt.subplots(2, 2, figsize=(2 * (0.8 * ncol + 2.0), 2 * (0.5 * nrow + 1.5)), squeeze=False)
        for a, (title, v, unit, kind) in zip(ax.ravel(), panels):
            z = grid_of(v)
            if kind == "anees":
                lz = np.log10(z / dof)
                span = max(0.5, float(np.nanmax(np.abs(lz)))) if np.isfinite(lz).any() else 1.0
                im = a.imshow(np.ma.masked_invalid(lz), cmap="RdBu_r", vmin=-span, vmax=span, origin="lower",
                               aspect="auto")
                cb = fig.colorbar(im, ax=a)
                ticks = [x for x in (0.1, 0.3, 0.5, 1, 2, 3, 10) if abs(math.log10(x)) <= span + 1e-9]
                cb.set_ticks([math.log10(x) for x in ticks], labels=[f"{x * dof:.3g}" for x in ticks])
                cb.set_label(f"ANEES (dof {dof:g}: {dof:g} is consistent)", fontsize=8)
                bright = np.abs(lz) > 0.6 * span
            else:
                im = a.imshow(np.ma.masked_invalid(z), cmap="viridis", origin="lower", aspect="auto")
                cb = fig.colorbar(im, ax=a)
                cb.set_label(f"[{unit}]", fontsize=8)
                zmin, zmax = np.nanmin(z, initial=np.inf), np.nanmax(z, initial=-np.inf)
                bright = z < zmin + 0.5 * (zmax - zmin) if np.isfinite(zmax) else np.zeros_like(z, bool)
            a.set_facecolor("0.85")
            for k, (c, r) in enumerate(pos):
                extra = f"\n{int(self.div[k] + self.fail[k])} not ok" if self.div[k] + self.fail[k] else ""
                txt = (f"{z[r, c]:.3g}" if np.isfinite(z[r, c]) else "no ok run") + extra
                a.text(c, r, txt, ha="center", va="center", fontsize=7,
                       color="white" if np.isfinite(z[r, c]) and bright[r, c] else "black")
            a.set_xticks(range(ncol), values[0], fontsize=8)
            a.set_yticks(range(nrow), values[1], fontsize=8)
            a.set_xlabel(names[0], fontsize=9)
            a.set_ylabel(names[1], fontsize=9)
            a.set_title(title, fontsize=9)
        for a in ax.ravel()[len(panels):]:
            a.set_visible(False)
        self.suptitle(fig, "Consistency and accuracy over the grid (ok runs of each cell)")
        fig.tight_layout()
        self.save(fig, "heatmap")

    def draw(self):
        self.mc_by()
        self.anees_by()
        self.anees_summary_by()
        self.rms_runs_by()
        self.heatmap_by()


# ---- post hoc groups (--by a dispersed target) ---------------------------------------------

POST_HOC_BINS = 4  # equal-count bins of a continuous target's values (fewer if it has fewer distinct values)
DISCRETE = ("choice", "grid_values", "fixed")  # distributions whose values are the groups themselves


def split_component(name):
    """'a.b[2]' -> ('a.b', 2); 'a.b' -> ('a.b', None)."""
    m = re.fullmatch(r"(.+)\[(\d+)\]", name)
    return (m.group(1), int(m.group(2))) if m else (name, None)


def distinct_texts(values, formats, numbers=False):
    """Texts of the sorted distinct values by the first format that keeps them distinct (numbers: and
    within a tenth of the smallest gap between two of them, so that edges read as they are)."""
    gap = float(np.min(np.diff(values))) if numbers and len(values) > 1 else math.inf
    for fmt in formats:
        out = [fmt(x) for x in values]
        if len(set(out)) == len(values) and (not numbers or all(abs(float(t) - x) <= 0.1 * gap
                                                                 for t, x in zip(out, values))):
            break
    return out


def post_hoc_groups(ds, component, n):
    """The groups of a dispersed target's samples (/runs/params/<target>, one component of a vector) over
    the first n runs: (group of each run, labels, unit, ordered, how). Strings, and numbers of a discrete
    distribution (choice, grid values) or of at most POST_HOC_BINS distinct values: one group per value,
    sorted; other numbers: POST_HOC_BINS equal-count bins with edges at the quantiles of the values (a
    value on an edge in the bin above, as navmc summarize). Raises ValueError for a vector without a
    valid component or a component of a scalar."""
    unit = text_attr(ds.attrs.get("units", ""))
    dist = text_attr(ds.attrs.get("distribution", ""))
    v = ds[:n]
    if ds.dtype.kind in "OSU":
        if component is not None:
            raise ValueError(f"{ds.name} holds names, not a vector: --by {ds.name[len('/runs/params/'):]}")
        v = [x.decode() if isinstance(x, bytes) else str(x) for x in v]
        labels = sorted(set(v))
        return np.array([labels.index(x) for x in v], np.int64), labels, "", False, "one group per preset"
    target = ds.name[len("/runs/params/"):]
    if v.ndim > 1:
        if component is None or component >= v.shape[1]:
            raise ValueError(f"{ds.name} is a vector of {v.shape[1]} components: group by one, "
                             f"e.g. --by {target}[0]")
        v = v[:, component]
    elif component is not None:
        raise ValueError(f"{ds.name} is not a vector: --by {target}")
    epoch = unit == "ns" and "epoch" in ds.attrs  # a time target: ns since 1970, labelled as UTC date-times

    def texts(values):
        nonlocal unit
        if not epoch:
            return distinct_texts(values, [lambda x, p=p: f"{x:.{p}g}" for p in range(3, 10)], numbers=True)
        utc = [datetime.datetime.fromtimestamp(x / 1e9, datetime.timezone.utc) for x in values]
        day = {t.strftime("%Y-%m-%d") for t in utc}
        unit = f"UTC, {day.pop()}" if len(day) == 1 else "UTC"  # one day: named once, the times alone
        styles = ("%H:%M", "%H:%M:%S") if ", " in unit else ("%Y-%m-%d", "%Y-%m-%d %H:%M", "%Y-%m-%d %H:%M:%S")
        return distinct_texts(utc, [lambda t, s=s: t.strftime(s) for s in styles])

    v = v.astype(float)
    distinct = np.unique(v)
    if dist in DISCRETE or distinct.size <= POST_HOC_BINS:
        labels = texts(distinct.tolist())
        return np.searchsorted(distinct, v), labels, unit, True, "one group per value"
    edges = np.quantile(v, np.arange(1, POST_HOC_BINS) / POST_HOC_BINS)
    group = np.searchsorted(edges, v, side="right")
    used = np.unique(group)  # tied values can leave a bin empty: dropped
    bounds = np.concatenate([[v.min()], edges, [v.max()]])
    text = dict(zip(np.unique(bounds).tolist(), texts(np.unique(bounds).tolist())))
    sep = ",\n" if max(len(t) for t in text.values()) > 8 else ", "
    labels = [f"[{text[bounds[k]]}{sep}{text[bounds[k + 1]]}{']' if k == POST_HOC_BINS - 1 else ')'}" for k in used]
    how = f"{used.size} equal-count bins of the values"
    return np.searchsorted(used, group), labels, unit, True, how


class PostHocPlotter(GroupPlotter):
    """Figures of a grouping after the fact by a dispersed target (/runs/params/<target>): the per-run
    metrics only, since the per-epoch statistics of a group exist only for declared groupings."""

    def __init__(self, f, flt, outdir, label, grouping, target, component):
        Plotter.__init__(self, f, flt, outdir, label)
        self.grouping = grouping
        self.g = None
        self.method = "post_hoc"
        self.grid = None
        self.source = f"/runs/params/{target}"
        self.group, self.labels, self.unit, ordered, self.how = post_hoc_groups(f[self.source], component, self.n)
        self.ng = len(self.labels)
        status = f["runs/status"][: self.n] if "runs/status" in f else np.zeros(self.n, np.uint8)
        self.ok, self.div, self.fail = (np.bincount(self.group[status == c], minlength=self.ng) for c in (0, 1, 2))
        self.counts = [counts_text(int(self.ok[k]), int(self.div[k]), int(self.fail[k])) for k in range(self.ng)]
        self.short = list(self.labels)
        self.what = grouping + (f" [{self.unit}]" if self.unit else "")
        self.colours = group_colours(self.ng, ordered)

    def run_groups(self):
        return self.group

    def stats(self, k):
        return None  # no per-epoch statistics for a post hoc group

    def suptitle(self, fig, text):
        fig.suptitle(f"{text}\n{self.label}, {FILTER_TITLE[self.flt]}, by {self.what}, grouped post hoc\n"
                     "(per-run metrics only; declare analysis.group_by for per-group χ² statistics)", fontsize=10)

    def strip_rect(self, fig, lines):
        # In inches (a column of panels is tall): the footnote below, the three title lines above.
        height = fig.get_figheight()
        return (0, (0.1 + 0.16 * lines) / height, 1, 1 - 0.15 / height)

    def draw(self):
        self.rms_runs_by()
        self.nees_runs_by()


def no_grouping(f, args):
    """Why --by names neither a declared grouping nor a dispersed target: the ones the file has."""
    have = list(f["groups"].keys()) if "groups" in f else []
    params = f.get("runs/params")
    targets = list(params.keys()) if params is not None else []
    vectors = [t for t in targets if params[t].ndim > 1]
    if have:
        why = f"'{args.by}' is neither a grouping nor a dispersed target; this file's groupings: {', '.join(have)}"
    else:
        why = (f"no grouping '{args.by}': this file has no /groups (declare [analysis] group_by in the campaign; "
               "a killed campaign has none), and it is not a dispersed target")
    example = f"{vectors[0]}[0]" if vectors else "target[i]"
    why += (f"; its dispersed targets, for a post hoc grouping (a vector one by component, e.g. {example}): "
            f"{', '.join(targets) if targets else 'none'}")
    print(f"{args.results}: {why}", file=sys.stderr)
    return 2


def plot_groups(f, args, outdir, label):
    """--by GROUPING: the grouped figures of a declared grouping, else post hoc of a dispersed target;
    exit status 2 for neither."""
    have = list(f["groups"].keys()) if "groups" in f else []
    if args.by not in have:
        target, component = split_component(args.by)
        if f"runs/params/{target}" not in f:
            return no_grouping(f, args)
        try:
            p = PostHocPlotter(f, args.filter, outdir, label, args.by, target, component)
        except ValueError as e:
            print(f"{args.results}: {e}", file=sys.stderr)
            return 2
        if p.ng == 0:
            print(f"{args.results}: no committed run to group", file=sys.stderr)
            return 2
        print(f"{args.by}: not a declared grouping of this file: grouped post hoc from {p.source}"
              f"{f' [{p.unit}]' if p.unit else ''} ({p.how}: "
              f"{', '.join(s.replace(chr(10), ' ') for s in p.short)}); per-run metrics only, no per-epoch χ² "
              "statistics (declare analysis.group_by for those)")
        if args.run is not None:
            print("note: --run is not used with --by (the single-run figures are not grouped)")
        os.makedirs(outdir, exist_ok=True)
        p.draw()
        print(f"wrote {len(p.written)} PNG(s) to {outdir}:")
        for path in p.written:
            print(f"  {path}")
        return 0
    g = f[f"groups/{args.by}"]
    if "label" not in g or not any(f"{k}/{args.filter}" in g for k in range(len(g["label"]))):
        print(f"{args.results}: /groups/{args.by} has no group statistics of the {args.filter} filter", file=sys.stderr)
        return 2
    if args.run is not None:
        print("note: --run is not used with --by (the single-run figures are not grouped)")
    os.makedirs(outdir, exist_ok=True)
    p = GroupPlotter(f, args.filter, outdir, label, args.by)
    p.draw()
    print(f"wrote {len(p.written)} PNG(s) to {outdir}:")
    for path in p.written:
        print(f"  {path}")
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("results", help="campaign results file (HDF5) from `navmc run`")
    ap.add_argument("-o", "--outdir", help="output folder (default: <stem>_plots/ next to the results file)")
    ap.add_argument("--run", type=int, help="run index for the single-run figures (default: the first kept)")
    ap.add_argument("--filter", choices=("radar", "egi"), default="radar", help="which filter (default radar)")
    ap.add_argument("--by", metavar="GROUPING",
                    help="draw the groups of a declared grouping (/groups/GROUPING), or post hoc of a dispersed "
                         "target (/runs/params/TARGET, TARGET[i] for a vector), instead of the pooled figures")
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
        if args.by is not None:
            return plot_groups(f, args, outdir, label)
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
