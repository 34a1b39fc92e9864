#!/usr/bin/python3
"""Overlay the campaign statistics of several results files written by `navmc run`.

Figures (PNG), for one filter (radar by default, or the loosely coupled EGI's own filter), one
colour per file:

- compare_<filter>_mc_<block>.png: the Monte Carlo RMS error (solid) and the mean 3σ (dashed)
  of each axis over time (from /stats).
- compare_<filter>_anees.png: ANEES of the full state with each file's two-sided χ² bounds (one
  shaded band when the files have the same bounds, else dashed bounds per file).
- compare_<filter>_anees_inertial.png: the same of the 21 inertial states alone, where the files'
  state dimensions differ (one treatment's extra states against another's).
- compare_<filter>_anees_blocks.png: the same per state block; compare_<filter>_anis.png: ANIS
  per measurement type.
- compare_<filter>_rms_runs.png: per-run RMS of each block (/runs/<filter>/rms, ok runs only):
  points, a median, and a box of quartiles for files of 10 or more ok runs.

The files must be comparable: the same filters (/layout attribute filters), the same measurement
types of each filter (names, dimensions, units), the same inertial blocks (the first seven: names,
offsets, sizes, units; the states beyond them may differ) and the same record epochs
(/stats/<filter>/t_s). Otherwise, or for a file that is not a finished navmc
results file (no /stats), the script names the difference and exits with status 2. The titles
name each file's campaign and the overrides that differ between the files.

    tools/plot_compare.py A.h5 B.h5 [C.h5 ...] [--labels A B ...] [-o OUTDIR] [--filter radar|egi]

Labels default to the file names without .h5; OUTDIR to <stem A>_vs_<stem B>..._compare/ next to
the first file. Displayed units as tools/plot_campaign.py (m, m/s, deg, µg, deg/h, ppm; cm and
cm/s for small per-run position and velocity RMS). Uses Debian's python3-h5py, python3-numpy and
python3-matplotlib (run with /usr/bin/python3).
"""
import argparse
import os
import sys

import h5py
import numpy as np

from plot_campaign import (BLOCKS, DISPLAY, FILTER_TITLE, FILTER_TYPES, FILE_UNITS, Line2D, chi2_overlay,
                           fitted_unit, log_if_wide, plt, strip_plot, text_attr)

LAYOUT_DATASETS = ("block", "block_offset", "block_size", "block_unit", "measurement_type", "measurement_dim",
                   "measurement_unit")
BLOCK_DATASETS = ("block", "block_offset", "block_size", "block_unit")  # compared on the inertial seven
INERTIAL_BLOCKS = len(BLOCKS)  # pos ... s_g, the layout's first blocks


class Incomparable(Exception):
    """The files cannot be overlaid; the message says why."""


def open_results(path):
    try:
        f = h5py.File(path, "r")
    except OSError as e:
        raise Incomparable(f"{path}: cannot open as HDF5: {e}")
    fmt = text_attr(f.attrs.get("format", ""))
    if fmt != "navmc-results 1":
        f.close()
        raise Incomparable(f"{path}: not a navmc campaign results file (format {fmt!r})")
    if "stats" not in f or "layout" not in f:
        status = text_attr(f.attrs.get("status", "?"))
        f.close()
        raise Incomparable(f"{path}: no /stats (status {status}: a killed or running campaign); "
                           f"resume it with navmc run ... --resume first")
    return f


def filters_of(f):
    return text_attr(f["layout"].attrs.get("filters", "")).split()


def layout_of(f, flt):
    g = f[f"layout/{flt}"]
    out = {}
    for name in LAYOUT_DATASETS:
        if name in g:
            d = g[name]
            out[name] = tuple(d.asstr()[()]) if d.dtype.kind == "O" else tuple(d[()].tolist())
    for name in BLOCK_DATASETS:
        if name in out:
            out[name] = out[name][:INERTIAL_BLOCKS]
    return out


def check_comparable(files, paths):
    """Raises Incomparable naming the first difference between the first file and another one."""
    base_filters = filters_of(files[0])
    for f, p in zip(files[1:], paths[1:]):
        if filters_of(f) != base_filters:
            raise Incomparable(f"not comparable: different filters: {paths[0]}: {' '.join(base_filters) or '(none)'}; "
                               f"{p}: {' '.join(filters_of(f)) or '(none)'}")
    for flt in base_filters:
        base = layout_of(files[0], flt)
        t0 = files[0].get(f"stats/{flt}/t_s")
        for f, p in zip(files[1:], paths[1:]):
            other = layout_of(f, flt)
            for key in base.keys() | other.keys():
                if base.get(key) != other.get(key):
                    raise Incomparable(f"not comparable: the {flt} filter's layout differs in {key}: "
                                       f"{paths[0]}: {base.get(key)}; {p}: {other.get(key)}")
            t = f.get(f"stats/{flt}/t_s")
            if t0 is None or t is None:
                missing = paths[0] if t0 is None else p
                raise Incomparable(f"not comparable: {missing} has no /stats/{flt}/t_s")
            a, b = t0[()], t[()]
            if a.shape != b.shape or not np.array_equal(a, b):
                def span(x):
                    return f"{x.size} epochs" + (f", {x[0]:g} .. {x[-1]:g} s" if x.size else "")
                raise Incomparable(f"not comparable: different record epochs /stats/{flt}/t_s: "
                                   f"{paths[0]}: {span(a)}; {p}: {span(b)}")


class Comparer:
    def __init__(self, files, labels, flt, outdir):
        self.files = files
        self.labels = labels
        self.flt = flt
        self.outdir = outdir
        self.written = []
        cmap = plt.get_cmap("tab10")
        self.colours = [cmap(k % 10) for k in range(len(files))]
        # Widths decrease from the first file to the last, so that curves that coincide stay visible.
        self.widths = [max(0.8, 2.6 - 0.7 * k) for k in range(len(files))]
        self.n = [int(f.attrs.get("runs_committed", f["runs/index"].shape[0])) for f in files]
        self.ok = [int(f["stats"].attrs.get("runs_ok", 0)) for f in files]
        self.t = files[0][f"stats/{flt}/t_s"][()]
        # What tells the files apart: the campaign names and the overrides not common to all of them.
        overrides = [set(text_attr(f.attrs.get("campaign_overrides", "")).splitlines()) for f in files]
        common = set.intersection(*overrides)
        self.keys = []
        for f, lab, ov, n, ok in zip(files, labels, overrides, self.n, self.ok):
            extra = sorted(ov - common)
            self.keys.append(f"{lab}: {text_attr(f.attrs.get('campaign_name', '?'))}, {ok} of {n} runs ok"
                             + (f" ({', '.join(extra)})" if extra else ""))
        names = sorted({text_attr(f.attrs.get("campaign_name", "?")) for f in files})
        self.campaigns = " vs ".join(names) if len(names) > 1 else names[0]

    def note(self, msg):
        print(f"note: {msg}")

    def save(self, fig, name):
        path = os.path.join(self.outdir, f"compare_{self.flt}_{name}.png")
        fig.savefig(path, dpi=120)
        plt.close(fig)
        self.written.append(path)

    def suptitle(self, fig, text):
        fig.suptitle(f"{text}\n{self.campaigns}, {FILTER_TITLE.get(self.flt, self.flt)}: "
                     f"{' vs '.join(self.labels)}", fontsize=10)

    def file_handles(self, counts=True):
        return [Line2D([], [], color=c, lw=w, label=k if counts else lab)
                for c, w, k, lab in zip(self.colours, self.widths, self.keys, self.labels)]

    def check_units(self, ds, block):
        units = text_attr(ds.attrs.get("units", FILE_UNITS[block]))
        if units != FILE_UNITS[block]:
            raise Incomparable(f"{ds.file.filename}:{ds.name}: units '{units}', expected '{FILE_UNITS[block]}'")

    def stats(self, i):
        return self.files[i][f"stats/{self.flt}"]

    def mc(self):
        for b in BLOCKS:
            if not all(f"rms/{b}" in self.stats(i) and f"mean_3sigma/{b}" in self.stats(i)
                       for i in range(len(self.files))):
                self.note(f"/stats/{self.flt}/rms|mean_3sigma/{b} missing in a file: skipped")
                continue
            scale, unit, title, axes = DISPLAY[b]
            fig, ax = plt.subplots(3, 1, sharex=True, figsize=(10, 7.5))
            for j in range(3):
                arrays = []
                for i in range(len(self.files)):
                    s = self.stats(i)
                    self.check_units(s[f"rms/{b}"], b)
                    rms, m3 = s[f"rms/{b}"][:, j] * scale, s[f"mean_3sigma/{b}"][:, j] * scale
                    ax[j].plot(self.t, rms, color=self.colours[i], lw=self.widths[i])
                    ax[j].plot(self.t, m3, color=self.colours[i], lw=self.widths[i], ls="--")
                    arrays += [rms, m3]
                log_if_wide(ax[j], arrays)
                ax[j].set_ylabel(f"{axes[j]} [{unit}]")
                ax[j].grid(True, which="both", alpha=0.3)
            ax[-1].set_xlabel("time [s]")
            styles = [Line2D([], [], color="k", lw=1.2, label="Monte Carlo RMS error"),
                      Line2D([], [], color="k", lw=1.0, ls="--", label="mean 3σ (filter P)")]
            fig.legend(handles=self.file_handles() + styles, loc="lower center", ncol=2, fontsize=8)
            self.suptitle(fig, f"{title}: RMS over each file's ok runs vs mean 3σ")
            fig.tight_layout(rect=(0, 0.03 * ((len(self.files) + 3) // 2) + 0.02, 1, 1))
            self.save(fig, f"mc_{b}")

    def chi2_entries(self, path):
        return [(self.colours[i], f"{self.labels[i]} ({self.ok[i]} ok)", self.t, self.stats(i)[path])
                for i in range(len(self.files))]

    def chi2(self):
        if all("anees" in self.stats(i) for i in range(len(self.files))):
            fig, a = plt.subplots(figsize=(10, 5))
            handles = chi2_overlay(a, self.chi2_entries("anees"), "file", self.widths)
            dof = " / ".join(sorted({str(self.stats(i)["anees"].attrs.get("dof", "?")) for i in range(len(self.files))}))
            a.set_xlabel("time [s]")
            a.set_ylabel("ANEES [-]")
            a.legend(handles=handles, fontsize=8, loc="center left", bbox_to_anchor=(1.01, 0.5))
            self.suptitle(fig, f"Average NEES over each file's ok runs, full state (dof {dof})")
            fig.tight_layout()
            self.save(fig, "anees")
            dofs = [self.stats(i)["anees"].attrs.get("dof", -1) for i in range(len(self.files))]
            if len(set(dofs)) > 1 and all("anees_inertial" in self.stats(i) for i in range(len(self.files))):
                fig, a = plt.subplots(figsize=(10, 5))
                handles = chi2_overlay(a, self.chi2_entries("anees_inertial"), "file", self.widths)
                a.set_xlabel("time [s]")
                a.set_ylabel("ANEES [-]")
                a.legend(handles=handles, fontsize=8, loc="center left", bbox_to_anchor=(1.01, 0.5))
                self.suptitle(fig, "Average NEES over each file's ok runs, the 21 inertial states (dof 21)")
                fig.tight_layout()
                self.save(fig, "anees_inertial")
        else:
            self.note(f"/stats/{self.flt}/anees missing in a file: skipped")
        names = [b for b in BLOCKS if all(f"anees_block/{b}" in self.stats(i) for i in range(len(self.files)))]
        if names:
            fig, ax = plt.subplots(4, 2, sharex=True, figsize=(11, 10))
            flat = ax.ravel()
            for k, b in enumerate(names):
                handles = chi2_overlay(flat[k], self.chi2_entries(f"anees_block/{b}"), "file", self.widths)
                dof = self.stats(0)[f"anees_block/{b}"].attrs.get("dof", "?")
                flat[k].set_title(f"{b}: {DISPLAY[b][2].replace(' error', '')} (dof {dof})", fontsize=9)
                flat[k].set_ylabel("ANEES [-]")
            for a in flat[len(names):]:
                a.set_visible(False)
            # The last slot holds the legend (means and fractions inside are per file and block: see summarize).
            if len(names) < len(flat):
                leg = flat[-1]
                leg.set_visible(True)
                leg.axis("off")
                leg.legend(handles=self.file_handles(counts=False) + handles[len(self.files):], loc="center",
                           fontsize=8)
            for a in ax[-1]:
                a.set_xlabel("time [s]")
            ax[-2][1].xaxis.set_tick_params(labelbottom=True)
            ax[-2][1].set_xlabel("time [s]")
            self.suptitle(fig, "Average NEES per state block")
            fig.tight_layout()
            self.save(fig, "anees_blocks")
        types = [ty for ty in FILTER_TYPES.get(self.flt, ())
                 if all(f"anis/{ty}" in self.stats(i) for i in range(len(self.files)))]
        if types:
            fig, ax = plt.subplots(len(types), 1, sharex=True, figsize=(10, 2.8 * len(types) + 0.8), squeeze=False)
            for k, ty in enumerate(types):
                handles = chi2_overlay(ax[k][0], self.chi2_entries(f"anis/{ty}"), "file", self.widths)
                dof = self.stats(0)[f"anis/{ty}"].attrs.get("dof", "?")
                ax[k][0].set_title(f"{ty} (dof {dof})", fontsize=9)
                ax[k][0].set_ylabel("ANIS [-]")
                ax[k][0].legend(handles=handles, fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
            ax[-1][0].set_xlabel("time [s]")
            self.suptitle(fig, "Average NIS per measurement type (at record epochs)")
            fig.tight_layout()
            self.save(fig, "anis")

    def rms_runs(self):
        data = {}
        for b in BLOCKS:
            per = []
            for f, n in zip(self.files, self.n):
                path = f"runs/{self.flt}/rms/{b}"
                if path not in f:
                    break
                self.check_units(f[path], b)
                ok = f["runs/status"][:n] == 0
                per.append(f[path][:n][ok] * DISPLAY[b][0])
            else:
                data[b] = per
        if not data:
            self.note(f"/runs/{self.flt}/rms missing: per-run RMS figure skipped")
            return
        fig, ax = plt.subplots(4, 2, figsize=(11, 11))
        flat = ax.ravel()
        rng = np.random.default_rng(0)  # jitter of the points only
        for k, (b, per) in enumerate(data.items()):
            a = flat[k]
            scale, unit = fitted_unit(b, per)
            per = [x * scale for x in per]
            strip_plot(a, per, self.colours, rng)
            log_if_wide(a, per)
            a.set_xticks(range(len(per)), self.labels, fontsize=8, rotation=0 if len(per) <= 4 else 45)
            a.set_title(f"{b}: {DISPLAY[b][2].replace(' error', '')}", fontsize=9)
            a.set_ylabel(f"RMS [{unit}]")
            a.grid(True, which="both", axis="y", alpha=0.3)
        for a in flat[len(data):]:
            a.set_visible(False)
        if len(data) < len(flat):
            leg = flat[-1]
            leg.set_visible(True)
            leg.axis("off")
            leg.legend(handles=self.file_handles(), loc="center", fontsize=8)
        fig.text(0.5, 0.005, "boxes: quartiles, whiskers 5-95 % (files of ≥ 10 ok runs); dots: runs; bar: median",
                 ha="center", va="bottom", fontsize=8)
        self.suptitle(fig, "Per-run RMS error of each block (RMS over the record epochs of the 3-D error), ok runs")
        fig.tight_layout(rect=(0, 0.02, 1, 1))
        self.save(fig, "rms_runs")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("results", nargs="+", help="two or more campaign results files (HDF5) from `navmc run`")
    ap.add_argument("--labels", nargs="+", help="one label per file (default: the file names without .h5)")
    ap.add_argument("-o", "--outdir", help="output folder (default: <stems>_compare/ next to the first file)")
    ap.add_argument("--filter", choices=("radar", "egi"), default="radar", help="which filter (default radar)")
    args = ap.parse_args()
    if len(args.results) < 2:
        ap.error("give two or more results files")
    stems = [os.path.splitext(os.path.basename(p))[0] for p in args.results]
    labels = args.labels or (stems if len(set(stems)) == len(stems) else list(args.results))
    if len(labels) != len(args.results):
        ap.error(f"--labels: {len(labels)} labels for {len(args.results)} files")
    outdir = args.outdir or os.path.join(os.path.dirname(os.path.abspath(args.results[0])),
                                         "_vs_".join(stems) + "_compare")
    files = []
    try:
        for p in args.results:
            files.append(open_results(p))
        check_comparable(files, args.results)
        for f, p in zip(files, args.results):
            if f"stats/{args.filter}" not in f:
                hint = " (the egi filter exists only with sensors.egi.mode = loosely_coupled)" \
                    if args.filter == "egi" else ""
                raise Incomparable(f"{p}: no {args.filter} filter in this file{hint}; filters: {' '.join(filters_of(f))}")
        os.makedirs(outdir, exist_ok=True)
        c = Comparer(files, labels, args.filter, outdir)
        c.mc()
        c.chi2()
        c.rms_runs()
    except Incomparable as e:
        print(f"plot_compare.py: {e}", file=sys.stderr)
        return 2
    finally:
        for f in files:
            f.close()
    print(f"wrote {len(c.written)} PNG(s) to {outdir}:")
    for path in c.written:
        print(f"  {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
