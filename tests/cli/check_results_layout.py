#!/usr/bin/python3
"""Check that a campaign results file written by `navmc run` has the documented HDF5 layout.

    tests/cli/check_results_layout.py RESULTS.h5

The ground truth is engine/results.cpp (ResultsWriter). Checked:

- every root attribute, with its HDF5 type (string / u64 / i64 / f64) and allowed values
  (format, series, sampling, status), and campaign_toml not empty; run_first/run_last/run_count
  against /runs/index;
- /runs/{index,status,reason,end_time_s}, /timing/wall_time_s and /runs/params/*: present,
  documented dtypes (and each parameter's `distribution` and `nominal` attributes), first dimension runs_committed (>= while the status is "running": a file
  killed inside a checkpoint may hold rows past it), status codes in {0, 1, 2};
- /runs/<filter>/… for radar (always) and egi (optional): every metric, dtype and shape,
  the a priori metrics (RMS ≤ max) and one outage/<k> group per [[scenario.outages]] of the
  campaign text and overrides (final ≤ max, NaN in the same runs);
- /timeseries/<filter>/…: (R,), (R,T), (R,T,3) against its t_s of length T, aided in {0, 1};
  a rerun file's truth/, estimate/ and innovations/<type>/ (shapes, units, error = estimate −
  truth in the sensor blocks and ≈ the NED offset in position, NIS = νᵀS⁻¹ν, S symmetric
  positive definite, every update at an aided epoch and counted in /runs nis_count);
- /stats/<filter>/… (when present; a killed file has none): (E,), (E,3) against its t_s,
  lo <= hi where finite, inside in {0, 1} and consistent with average/lo/hi, the group
  attributes, and the status counts against /runs/status;
- every numeric dataset under /runs, /timing, /timeseries and /stats has a "units" attribute
  that is a string (and the documented unit where the layout fixes one); appendable
  (per-run) numeric datasets are chunked with deflate;
- /state (the exact statistics state): words (u64, 7 per sum) and integers (i64), whose status
  counts agree with /runs/status and whose series count with the /timeseries rows.

Prints "layout OK: …" and exits 0, or prints every problem and exits 1. Uses Debian's
python3-h5py and python3-numpy (run with /usr/bin/python3).
"""
import argparse
import re
import sys

import h5py
import numpy as np

FORMAT = "navmc-results 1"
# Every filter's columns follow its /layout/<filter> (blocks, sizes, units, measurement types);
# nothing below assumes a state count. What results/README.md documents of today's filters
# (the 21-state inertial error layout, 3 components per measurement type) is checked against it.
INS_BLOCKS = (("pos", 3, "m"), ("vel", 3, "m/s"), ("att", 3, "rad"), ("b_a", 3, "m/s2"), ("b_g", 3, "rad/s"),
              ("s_a", 3, "1"), ("s_g", 3, "1"))
DOCUMENTED = {
    "radar": (INS_BLOCKS, (("egi_position", 3, "m"), ("egi_velocity", 3, "m/s"), ("egi_attitude", 3, "rad"))),
    "egi": (INS_BLOCKS, (("gnss_position", 3, "m"), ("gnss_velocity", 3, "m/s"))),
}
STATUSES = ("running", "interrupted", "complete", "partial", "rerun", "segment")
STR, U64, I64, F64 = "str", "u64", "i64", "f64"
ROOT_ATTRS = {
    "format": STR, "navmc_version": STR, "build_id": STR, "created_utc": STR, "campaign_name": STR,
    "campaign_file": STR, "campaign_dir": STR, "campaign_toml": STR, "campaign_overrides": STR, "seed": U64,
    "runs_requested": U64, "sampling": STR, "series": STR, "record_rate_hz": F64, "stream_key": STR,
    "status": STR, "runs_committed": U64, "run_first": U64, "run_last": U64, "run_count": U64,
}
NUMPY_OF = {U64: np.dtype("<u8"), I64: np.dtype("<i8"), F64: np.dtype("<f8")}
PYTYPE_OF = {U64: np.uint64, I64: np.int64, F64: np.float64}


class Checker:
    def __init__(self, f):
        self.f = f
        self.problems = []
        self.notes = []
        self.datasets_checked = 0

    def bad(self, msg):
        self.problems.append(msg)

    # ---- attributes ------------------------------------------------------------------------

    def attr(self, obj, name, kind, where=None):
        """Checks that obj has attribute `name` of `kind`; returns its value or None."""
        where = where or obj.name
        if name not in obj.attrs:
            self.bad(f"{where}: attribute '{name}' missing")
            return None
        aid = obj.attrs.get_id(name)
        value = obj.attrs[name]
        if kind == STR:
            if h5py.check_string_dtype(aid.dtype) is None or not isinstance(value, str):
                self.bad(f"{where}: attribute '{name}' should be a string, is {aid.dtype} ({type(value).__name__})")
                return None
            return value
        if aid.dtype != NUMPY_OF[kind] or aid.shape not in ((), (1,)):
            self.bad(f"{where}: attribute '{name}' should be a scalar {kind}, is {aid.dtype} shape {aid.shape}")
            return None
        if aid.shape == (1,):
            value = value[0]
        if not isinstance(value, PYTYPE_OF[kind]):
            self.bad(f"{where}: attribute '{name}' reads as {type(value).__name__}, expected {PYTYPE_OF[kind].__name__}")
            return None
        return value

    # ---- datasets --------------------------------------------------------------------------

    def dataset(self, path, dtype, shape, units=None, appendable=False):
        """Checks a dataset. dtype: numpy dtype or "str"; shape: tuple with None for 'any';
        units: the required unit (None: any string; "" for strings: none required).
        Returns the data (numpy array) or None."""
        obj = self.f.get(path)
        path = "/" + path.lstrip("/")
        if obj is None:
            self.bad(f"{path}: missing")
            return None
        if not isinstance(obj, h5py.Dataset):
            self.bad(f"{path}: is a {type(obj).__name__}, expected a dataset")
            return None
        self.datasets_checked += 1
        ok = True
        if dtype == STR:
            info = h5py.check_string_dtype(obj.dtype)
            if info is None:
                self.bad(f"{path}: dtype {obj.dtype}, expected strings")
                ok = False
            elif info.length is not None:
                self.bad(f"{path}: fixed-length strings ({obj.dtype}), expected variable-length")
        elif obj.dtype != np.dtype(dtype):
            self.bad(f"{path}: dtype {obj.dtype}, expected {np.dtype(dtype)}")
            ok = False
        if len(obj.shape) != len(shape) or any(s is not None and s != o for s, o in zip(shape, obj.shape)):
            want = "(" + ", ".join("?" if s is None else str(s) for s in shape) + ")"
            self.bad(f"{path}: shape {obj.shape}, expected {want}")
            ok = False
        if units is not None and dtype != STR:
            got = obj.attrs.get("units")
            if isinstance(got, str) and got != units:
                self.bad(f"{path}: units '{got}', expected '{units}'")
        if appendable:
            if obj.chunks is None or not obj.maxshape or obj.maxshape[0] is not None:
                self.bad(f"{path}: not appendable (chunks {obj.chunks}, maxshape {obj.maxshape})")
            elif dtype != STR and obj.compression != "gzip":
                self.bad(f"{path}: chunked but not deflate-compressed (compression {obj.compression})")
        if not ok:
            return None
        data = obj[()]
        if dtype == STR:
            data = obj.asstr()[()]
        return data

    def units_everywhere(self, top):
        """Every numeric dataset under `top` has a string "units" attribute."""
        if top not in self.f:
            return

        def visit(name, obj):
            if not isinstance(obj, h5py.Dataset) or h5py.check_string_dtype(obj.dtype) is not None:
                return
            path = f"/{top}/{name}"
            if "units" not in obj.attrs:
                self.bad(f"{path}: numeric dataset without a 'units' attribute")
                return
            aid = obj.attrs.get_id("units")
            if h5py.check_string_dtype(aid.dtype) is None or not isinstance(obj.attrs["units"], str):
                self.bad(f"{path}: 'units' attribute is not a string ({aid.dtype})")

        self.f[top].visititems(visit)

    def members(self, path, expected):
        """Notes members of group `path` that the layout does not document."""
        g = self.f.get(path)
        if isinstance(g, h5py.Group):
            extra = sorted(set(g.keys()) - set(expected))
            if extra:
                self.notes.append(f"{path}: undocumented members {extra}")

    # ---- the file --------------------------------------------------------------------------

    def root(self):
        f = self.f
        a = {name: self.attr(f, name, kind, "/") for name, kind in ROOT_ATTRS.items()}
        if a["format"] is not None and a["format"] != FORMAT:
            self.bad(f"/: format '{a['format']}', expected '{FORMAT}'")
        if a["campaign_toml"] is not None and not a["campaign_toml"].strip():
            self.bad("/: campaign_toml is empty")
        if a["campaign_name"] is not None and not a["campaign_name"]:
            self.bad("/: campaign_name is empty")
        if a["created_utc"] is not None and not re.fullmatch(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ", a["created_utc"]):
            self.bad(f"/: created_utc '{a['created_utc']}' is not YYYY-MM-DDTHH:MM:SSZ")
        if a["sampling"] is not None and a["sampling"] not in ("monte_carlo", "latin_hypercube", "grid"):
            self.bad(f"/: sampling '{a['sampling']}' not one of monte_carlo, latin_hypercube, grid")
        if a["series"] is not None and a["series"] not in ("record", "full_rate"):
            self.bad(f"/: series '{a['series']}' not one of record, full_rate")
        if a["status"] is not None and a["status"] not in STATUSES:
            self.bad(f"/: status '{a['status']}' not one of {', '.join(STATUSES)}")
        if a["record_rate_hz"] is not None and not (np.isfinite(a["record_rate_hz"]) and a["record_rate_hz"] > 0):
            self.bad(f"/: record_rate_hz {a['record_rate_hz']} must be finite and > 0")
        status, series = a["status"], a["series"]
        if status == "rerun" and series not in (None, "full_rate"):
            self.bad(f"/: status 'rerun' with series '{series}' (expected full_rate)")
        if status in ("complete", "interrupted", "partial", "segment") and series not in (None, "record"):
            self.bad(f"/: status '{status}' with series '{series}' (expected record)")
        committed, requested = a["runs_committed"], a["runs_requested"]
        if committed is not None and requested is not None and series == "record":
            if committed > requested:
                self.bad(f"/: runs_committed {committed} > runs_requested {requested}")
            if status == "complete" and committed != requested:
                self.bad(f"/: status 'complete' but runs_committed {committed} != runs_requested {requested}")
            if status == "interrupted" and committed >= requested:
                self.bad(f"/: status 'interrupted' but runs_committed {committed} >= runs_requested {requested}")
        if committed is not None and a["run_count"] is not None and committed != a["run_count"]:
            self.bad(f"/: run_count {a['run_count']} != runs_committed {committed}")
        return a

    def row_count(self, a):
        """The per-run row count every /runs dataset must have (and whether more is tolerated)."""
        n = a["runs_committed"]
        if n is None:
            ds = self.f.get("runs/index")
            n = ds.shape[0] if isinstance(ds, h5py.Dataset) and ds.ndim == 1 else None
        return (None if n is None else int(n)), a["status"] == "running"

    def runs(self, a, n, lenient):
        f = self.f
        if "runs" not in f:
            self.bad("/runs: missing")
            return None, {}
        rows = {}

        def col(path, dtype, inner=(), units=None):
            ds = f.get(path)
            shape = ((ds.shape[0] if lenient and isinstance(ds, h5py.Dataset) and ds.ndim >= 1 else n),) + inner
            data = self.dataset(path, dtype, shape, units, appendable=True)
            if data is not None:
                rows[path] = data.shape[0]
                if lenient and n is not None and data.shape[0] < n:
                    self.bad(f"/{path}: {data.shape[0]} rows < runs_committed {n}")
            return data

        index = col("runs/index", "<u8", units="1")
        status = col("runs/status", "u1", units="1")
        reason = col("runs/reason", STR)
        end = col("runs/end_time_s", "<f8", units="s")
        wall = col("timing/wall_time_s", "<f8", units="s")
        if "runs/status" in f:
            self.attr(f["runs/status"], "codes", STR)
        # A killed file is valid up to runs_committed rows; check the contents of those only.
        m = n if n is not None else None
        cut = (lambda x: x if x is None or m is None else x[:m])
        index, status, reason, end, wall = map(cut, (index, status, reason, end, wall))
        if status is not None:
            badcodes = sorted(set(np.unique(status).tolist()) - {0, 1, 2})
            if badcodes:
                self.bad(f"/runs/status: codes {badcodes} outside {{0, 1, 2}}")
            if reason is not None and len(reason) == len(status):
                for k in np.flatnonzero(status == 0)[:1000]:
                    if reason[k] != "":
                        self.bad(f"/runs/reason[{k}]: '{reason[k]}' for a run with status ok (expected empty)")
                        break
                for k in np.flatnonzero(status == 2)[:1000]:
                    if reason[k] == "":
                        self.bad(f"/runs/reason[{k}]: empty for a failed run")
                        break
        if index is not None:
            if a["series"] == "record" and not np.array_equal(index, np.arange(len(index), dtype=np.uint64)):
                self.bad("/runs/index: not 0, 1, 2, … in a record-series file")
            if len(np.unique(index)) != len(index):
                self.bad("/runs/index: repeated run indices")
        if end is not None and np.any(~np.isfinite(end) | (end < 0)):
            self.bad("/runs/end_time_s: negative or non-finite values")
        if wall is not None and np.any(~np.isfinite(wall) | (wall < 0)):
            self.bad("/timing/wall_time_s: negative or non-finite values")
        self.params(n, lenient, col)
        outputs = cut(col("runs/egi_output/outputs", "<i8", units="1"))
        for name, unit in (("pos_rms_m", "m"), ("vel_rms_mps", "m/s"), ("att_rms_rad", "rad")):
            v = cut(col(f"runs/egi_output/{name}", "<f8", units=unit))
            if v is not None and np.any(v[np.isfinite(v)] < 0):
                self.bad(f"/runs/egi_output/{name}: negative RMS")
            if v is not None and status is not None and outputs is not None and np.any(
                    np.isnan(v[:len(status)]) & (status[:len(v)] == 0) & (outputs[:len(v)] > 0)):
                self.bad(f"/runs/egi_output/{name}: NaN in a run that ended ok with EGI outputs")
        if outputs is not None and np.any(outputs < 0):
            self.bad("/runs/egi_output/outputs: negative counts")
        self.members("runs/egi_output", ("outputs", "pos_rms_m", "vel_rms_mps", "att_rms_rad"))
        if "egi" in self.f.get("runs", {}):
            fixes = cut(col("runs/gnss/fixes", "<i8", units="1"))
            outages = cut(col("runs/gnss/outages", "<i8", units="1"))
            cut(col("runs/gnss/mean_satellites", "<f8", units="1"))
            cut(col("runs/gnss/mean_pdop", "<f8", units="1"))
            if fixes is not None and outages is not None and (np.any(fixes < 0) or np.any(outages < 0)):
                self.bad("/runs/gnss: negative fix or outage counts")
        if "flight" in self.f.get("runs", {}):  # 6-DOF campaigns
            lat = cut(col("runs/flight/max_lateral_miss_m", "<f8", units="m"))
            ver = cut(col("runs/flight/max_vertical_miss_m", "<f8", units="m"))
            passed = cut(col("runs/flight/waypoints_passed", "<i8", units="1"))
            done = cut(col("runs/flight/route_complete", "u1", units="1"))
            sat = cut(col("runs/flight/saturated_steps", "<i8", units="1"))
            cut(col("runs/flight/trim_residual", "<f8", units="1"))
            if passed is not None and sat is not None and (np.any(passed < 0) or np.any(sat < 0)):
                self.bad("/runs/flight: negative waypoint or saturation counts")
            if done is not None and np.any((done != 0) & (done != 1)):
                self.bad("/runs/flight/route_complete: values outside {0, 1}")
            for name, m in (("max_lateral_miss_m", lat), ("max_vertical_miss_m", ver)):
                if m is not None and passed is not None and np.any(np.isfinite(m) != (passed > 0)):
                    self.bad(f"/runs/flight/{name}: NaN exactly where no waypoint was passed — violated")
            self.members("runs/flight", ("max_lateral_miss_m", "max_vertical_miss_m", "waypoints_passed",
                                         "route_complete", "saturated_steps", "trim_residual"))
        self.members("runs", ("index", "status", "reason", "end_time_s", "params", "egi_output", "group", "gnss", "flight")
                     + tuple(self.layout))
        self.members("timing", ("wall_time_s",))
        return status, rows

    def params(self, n, lenient, col):
        g = self.f.get("runs/params")
        if g is None:
            return  # a campaign without dispersions has no /runs/params
        if not isinstance(g, h5py.Group):
            self.bad("/runs/params: not a group")
            return

        def visit(name, obj):
            if not isinstance(obj, h5py.Dataset):
                return
            path = f"runs/params/{name}"
            self.attr(obj, "distribution", STR)
            if h5py.check_string_dtype(obj.dtype) is not None:
                col(path, STR)
                self.attr(obj, "nominal", STR)  # the nominal preset's name
            elif obj.dtype == np.dtype("<i8"):
                col(path, "<i8", units="ns")
                self.attr(obj, "epoch", STR)
                self.attr(obj, "nominal", I64)  # ns, like the samples
            elif obj.dtype == np.dtype("<f8"):
                col(path, "<f8", (3,) if obj.ndim == 2 else ())
                if obj.ndim == 2 and obj.shape[1] != 3:
                    self.bad(f"/{path}: vector parameter with {obj.shape[1]} components, expected 3")
                if obj.ndim == 1:
                    self.attr(obj, "nominal", F64)  # in the samples' unit
                elif "nominal" not in obj.attrs:
                    self.bad(f"/{path}: attribute 'nominal' missing")
                else:
                    aid = obj.attrs.get_id("nominal")
                    if aid.dtype != np.dtype("<f8") or aid.shape != (obj.shape[1],):
                        self.bad(f"/{path}: attribute 'nominal' should be f64 ({obj.shape[1]},), "
                                 f"is {aid.dtype} {aid.shape}")
            else:
                self.bad(f"/{path}: dtype {obj.dtype}, expected f64, i64 (time) or string (preset)")

        g.visititems(visit)

    def layouts(self):
        """Reads /layout: {filter: {"states", "blocks": [(name, size, unit)], "types": [(name, dim, unit)]}},
        in the order a run runs the filters."""
        g = self.f.get("layout")
        if not isinstance(g, h5py.Group):
            self.bad("/layout: missing (every filter's columns follow it)")
            return {}
        order = self.attr(g, "filters", STR, "/layout")
        names = order.split() if order else []
        if sorted(names) != sorted(k for k in g.keys() if isinstance(g[k], h5py.Group)):
            self.bad(f"/layout: attribute filters '{order}' does not list its groups {sorted(g.keys())}")
        out = {}
        for flt in names:
            lg = g.get(flt)
            if not isinstance(lg, h5py.Group):
                continue
            read = lambda k: lg[k][()] if isinstance(lg.get(k), h5py.Dataset) else None
            text = lambda v: [x.decode() if isinstance(x, bytes) else str(x) for x in v]
            blk, off, size, unit = read("block"), read("block_offset"), read("block_size"), read("block_unit")
            mt, md, mu = read("measurement_type"), read("measurement_dim"), read("measurement_unit")
            states = self.attr(lg, "states", I64, f"/layout/{flt}")
            self.attr(lg, "aiding_period_s", F64, f"/layout/{flt}")
            if any(v is None for v in (blk, off, size, unit, mt, md, mu)) or states is None:
                self.bad(f"/layout/{flt}: incomplete (block, block_offset, block_size, block_unit, "
                         "measurement_type, measurement_dim, measurement_unit, attribute states)")
                continue
            blocks = list(zip(text(blk), (int(x) for x in size), text(unit)))
            types = list(zip(text(mt), (int(x) for x in md), text(mu)))
            expect = 0
            for (name, sz, _), o in zip(blocks, off):
                if int(o) != expect or sz < 1:
                    self.bad(f"/layout/{flt}: block {name} at offset {int(o)} size {sz}: blocks not contiguous from 0")
                expect = int(o) + sz
            if expect != states:
                self.bad(f"/layout/{flt}: blocks cover {expect} states, attribute states is {states}")
            if any(d < 1 for _, d, _ in types):
                self.bad(f"/layout/{flt}: a measurement type of dimension < 1")
            doc = DOCUMENTED.get(flt)
            if doc is not None and (tuple(blocks) != doc[0] or tuple(types) != doc[1]):
                self.bad(f"/layout/{flt}: {blocks} / {types} differs from results/README.md's {doc}")
            out[flt] = {"states": states, "blocks": blocks, "types": types}
        if "radar" not in out:
            self.bad("/layout: no radar filter")
        return out

    def run_metrics(self, flt, n, lenient):
        r = f"runs/{flt}/"
        data = {}

        def col(path, dtype, inner=(), units=None):
            ds = self.f.get(path)
            shape = ((ds.shape[0] if lenient and isinstance(ds, h5py.Dataset) and ds.ndim >= 1 else n),) + inner
            d = self.dataset(path, dtype, shape, units, appendable=True)
            if d is not None:
                data[path] = d[:n] if n is not None else d
            return d

        col(r + "nees_mean", "<f8", units="1")
        for b, _, unit in self.layout[flt]["blocks"]:
            col(r + f"nees_block_mean/{b}", "<f8", units="1")
            for what in ("rms", "final", "max"):
                col(r + f"{what}/{b}", "<f8", units=unit)
        for t, _, _ in self.layout[flt]["types"]:
            col(r + f"nis_mean/{t}", "<f8", units="1")
            for what in ("nis_count", "rejected_count"):
                cnt = col(r + f"{what}/{t}", "<i8", units="1")
                if cnt is not None and np.any(cnt < 0):
                    self.bad(f"/{r}{what}/{t}: negative counts")
        for blk, size, _ in self.layout[flt]["blocks"]:
            if blk not in ("s_a", "s_g"):  # the blocks whose convergence a campaign measures
                continue
            c = r + f"convergence/{blk}/"
            for how in ("covariance", "error"):
                t = col(c + f"by_{how}_s", "<f8", (size,), "s")
                flag = col(c + f"converged_by_{how}", "u1", (size,), "1")
                if flag is not None:
                    fl = flag[:n] if n is not None else flag
                    if np.any((fl != 0) & (fl != 1)):
                        self.bad(f"/{c}converged_by_{how}: values outside {{0, 1}}")
                    if t is not None and t.shape == flag.shape:
                        tt = t[:n] if n is not None else t
                        if np.any(np.isfinite(tt) != (fl == 1)):
                            self.bad(f"/{c}: by_{how}_s is NaN exactly where converged_by_{how} is 0 — violated")
        # A priori metrics (just before every update): RMS ≤ max where both are finite.
        col(r + "nees_prior_mean", "<f8", units="1")
        for b, _, unit in self.layout[flt]["blocks"]:
            rms, mx = col(r + f"rms_prior/{b}", "<f8", units=unit), col(r + f"max_prior/{b}", "<f8", units=unit)
            if rms is not None and mx is not None and rms.shape == mx.shape:
                both = np.isfinite(rms) & np.isfinite(mx)
                if np.any(rms[both] > mx[both] * (1 + 1e-12)):
                    self.bad(f"/{r}rms_prior/{b}: larger than max_prior/{b}")
        # The drift over each aiding outage: k = 0 … K−1, K the campaign's [[scenario.outages]].
        og = self.f.get(r + "outage")
        keys = sorted(og.keys(), key=lambda k: int(k) if k.isdigit() else -1) if isinstance(og, h5py.Group) else []
        if keys != [str(k) for k in range(len(keys))]:
            self.bad(f"/{r}outage: groups {keys}, expected 0 … K−1")
        if self.outages is not None and len(keys) != self.outages:
            self.bad(f"/{r}outage: {len(keys)} outage group(s), the campaign has {self.outages} [[scenario.outages]]")
        for k in keys:
            o = f"{r}outage/{k}/"
            end = col(o + "nees_end", "<f8", units="1")
            for b, _, unit in self.layout[flt]["blocks"]:
                fin, mx = col(o + f"final/{b}", "<f8", units=unit), col(o + f"max/{b}", "<f8", units=unit)
                if fin is None or mx is None or end is None or not fin.shape == mx.shape == end.shape:
                    continue
                if np.any(np.isfinite(fin) != np.isfinite(mx)) or np.any(np.isfinite(fin) != np.isfinite(end)):
                    self.bad(f"/{o}: final/{b}, max/{b} and nees_end are not NaN in the same runs")
                both = np.isfinite(fin) & np.isfinite(mx)
                if np.any(fin[both] > mx[both]):
                    self.bad(f"/{o}final/{b}: larger than max/{b} (the final error is one of the samples)")
            self.members(o.rstrip("/"), ("final", "max", "nees_end"))
        self.members(f"runs/{flt}", ("nees_mean", "nees_block_mean", "rms", "final", "max", "nis_mean",
                                     "nis_count", "rejected_count", "convergence", "rms_prior", "max_prior", "nees_prior_mean")
                     + (("outage",) if keys else ()))
        return {k: v.shape[0] for k, v in data.items()}

    def timeseries(self, flt, a, n, index):
        s = f"timeseries/{flt}/"
        if s.rstrip("/") not in self.f:
            self.bad(f"/{s.rstrip('/')}: missing")
            return None
        t = self.dataset(s + "t_s", "<f8", (None,), "s")
        T = None if t is None else t.shape[0]
        if t is not None:
            if T and (np.any(~np.isfinite(t)) or np.any(np.diff(t) <= 0) or t[0] <= 0):
                self.bad(f"/{s}t_s: not finite, positive and strictly increasing")
            rate = a["record_rate_hz"]
            if a["series"] == "record" and rate and T and not np.allclose(t, np.arange(1, T + 1) / rate, rtol=1e-9, atol=1e-9):
                self.bad(f"/{s}t_s: not k / record_rate_hz (k = 1 … {T}) in a record-series file")
        run = self.dataset(s + "run", "<u8", (None,), "1", appendable=True)
        R = None if run is None else run.shape[0]
        if run is not None:
            if n is not None and a["status"] != "running" and R > n:
                self.bad(f"/{s}run: {R} rows > runs_committed {n}")
            if a["series"] == "record" and not np.array_equal(run, np.arange(R, dtype=np.uint64)):
                self.bad(f"/{s}run: not 0, 1, … {R - 1} in a record-series file")
            if index is not None and not np.all(np.isin(run, index)):
                self.bad(f"/{s}run: run indices not in /runs/index")
        for b, size, unit in self.layout[flt]["blocks"]:
            self.dataset(s + f"error/{b}", "<f8", (R, T, size), unit, appendable=True)
            sig = self.dataset(s + f"sigma/{b}", "<f8", (R, T, size), unit, appendable=True)
            if sig is not None and np.any(sig[np.isfinite(sig)] < 0):
                self.bad(f"/{s}sigma/{b}: negative σ")
            self.dataset(s + f"nees_block/{b}", "<f8", (R, T), "1", appendable=True)
        self.dataset(s + "nees", "<f8", (R, T), "1", appendable=True)
        for ty, _, _ in self.layout[flt]["types"]:
            self.dataset(s + f"nis/{ty}", "<f8", (R, T), "1", appendable=True)
        aided = self.dataset(s + "aided", "u1", (R, T), "1", appendable=True)
        if aided is not None and np.any((aided[()] != 0) & (aided[()] != 1)):
            self.bad(f"/{s}aided: values outside {{0, 1}}")
        members = ("t_s", "run", "error", "sigma", "nees_block", "nees", "nis", "aided")
        if a["series"] == "full_rate":
            members += ("truth", "estimate", "innovations")
            if R == 1 and T is not None and aided is not None:
                self.rerun_detail(flt, s, T, t, aided[0])
        self.members(s.rstrip("/"), members)
        return R, T, t

    # The columns of a rerun file's truth/ and estimate/ (engine/pipeline.hpp, kStateQuantities).
    STATE_QUANTITIES = (("latitude", 1, "rad"), ("longitude", 1, "rad"), ("height", 1, "m"), ("velocity", 3, "m/s"),
                        ("attitude", 3, "rad"), ("b_a", 3, "m/s2"), ("b_g", 3, "rad/s"), ("s_a", 3, "1"),
                        ("s_g", 3, "1"))

    def rerun_detail(self, flt, s, T, t, aided):
        """A rerun file's truth, estimate and innovations of one filter (K = 1 run)."""
        q = {}
        for which in ("truth", "estimate"):
            for name, size, unit in self.STATE_QUANTITIES:
                shape = (1, T) if size == 1 else (1, T, size)
                d = self.dataset(s + f"{which}/{name}", "<f8", shape, unit)
                if d is not None:
                    q[which, name] = d[0]
            self.members(s + which, [n for n, _, _ in self.STATE_QUANTITIES])
        if len(q) == 2 * len(self.STATE_QUANTITIES):
            for b in ("b_a", "b_g", "s_a", "s_g"):
                e = self.f.get(s + f"error/{b}")
                if e is not None and not np.allclose(e[0], q["estimate", b] - q["truth", b], rtol=1e-12, atol=1e-18,
                                                     equal_nan=True):
                    self.bad(f"/{s}error/{b}: not estimate/{b} − truth/{b}")
            e = self.f.get(s + "error/pos")
            if e is not None:
                # The NED offset of the estimate from the truth, to first order (sub-mm at these errors).
                a_e, f_e = 6378137.0, 1.0 / 298.257223563
                e2 = f_e * (2 - f_e)
                lat, h = q["truth", "latitude"], q["truth", "height"]
                sl = np.sin(lat)
                M = a_e * (1 - e2) / (1 - e2 * sl * sl) ** 1.5
                N = a_e / np.sqrt(1 - e2 * sl * sl)
                ned = np.stack([(q["estimate", "latitude"] - lat) * (M + h),
                                (q["estimate", "longitude"] - q["truth", "longitude"]) * (N + h) * np.cos(lat),
                                -(q["estimate", "height"] - h)], axis=1)
                ok = np.isfinite(ned[:, 0])
                if np.any(np.abs(ned[ok] - e[0][ok]) > 1e-3 + 1e-6 * np.abs(e[0][ok])):
                    self.bad(f"/{s}error/pos: not the NED offset of estimate/ from truth/ position")
        status = self.f["runs/status"][0] if isinstance(self.f.get("runs/status"), h5py.Dataset) else None
        for ty, dim, unit in self.layout[flt]["types"]:
            p = s + f"innovations/{ty}/"
            tu = self.dataset(p + "t_s", "<f8", (None,), "s")
            U = None if tu is None else tu.shape[0]
            sq = "1" if unit == "1" else re.sub(r"([A-Za-z]+)(\d*)", lambda m: m[1] + str(2 * int(m[2] or 1)), unit)
            nu = self.dataset(p + "nu", "<f8", (U, dim), unit)
            S = self.dataset(p + "S", "<f8", (U, dim, dim), sq)
            nis = self.dataset(p + "nis", "<f8", (U,), "1")
            rej = self.dataset(p + "rejected", "u1", (U,), "1")
            self.members(p.rstrip("/"), ("t_s", "nu", "S", "nis", "rejected"))
            if any(x is None for x in (tu, nu, S, nis, rej)) or U == 0:
                continue
            if np.any(np.diff(tu) < 0):
                self.bad(f"/{p}t_s: not in time order")
            if np.any((rej != 0) & (rej != 1)) or np.sum(rej) > 1 or (np.sum(rej) == 1 and rej[-1] != 1):
                self.bad(f"/{p}rejected: not 0 except (a diverged run) its last update")
            if np.any(np.abs(S - np.swapaxes(S, 1, 2)) > 1e-9 * np.abs(S).max(axis=(1, 2), keepdims=True)):
                self.bad(f"/{p}S: not symmetric")
            try:
                x = np.linalg.solve(S, nu[..., None])[..., 0]
                calc = np.einsum("ui,ui->u", nu, x)
                if np.any(np.linalg.eigvalsh(S)[:, 0] <= 0):
                    self.bad(f"/{p}S: not positive definite")
                if not np.allclose(calc, nis, rtol=1e-9, atol=1e-12):
                    self.bad(f"/{p}nis: not νᵀ S⁻¹ ν of nu and S")
            except np.linalg.LinAlgError:
                self.bad(f"/{p}S: singular")
            applied = tu[rej == 0]
            idx = np.searchsorted(t, applied)
            if np.any(idx >= len(t)) or not np.allclose(t[np.minimum(idx, len(t) - 1)], applied, rtol=0, atol=1e-9):
                self.bad(f"/{p}t_s: an update not at a series epoch of /{s}t_s")
            elif status == 0 and np.any(aided[idx] != 1):
                self.bad(f"/{p}t_s: an update at an epoch /{s}aided says was not updated")
            cnt = self.f.get(f"runs/{flt}/nis_count/{ty}")
            rej_cnt = self.f.get(f"runs/{flt}/rejected_count/{ty}")
            if status == 0 and cnt is not None and rej_cnt is not None:
                if int(cnt[0]) != int(np.sum(rej == 0)) or int(rej_cnt[0]) != int(np.sum(rej != 0)):
                    self.bad(f"/{p}: {int(np.sum(rej == 0))} updates applied and {int(np.sum(rej != 0))} skipped, "
                             f"/runs/{flt} nis_count/{ty} says {int(cnt[0])}, rejected_count {int(rej_cnt[0])}")

    def chi2(self, path, E, dof, prob, runs_ok):
        g = self.f.get(path)
        if not isinstance(g, h5py.Group):
            self.bad(f"/{path}: missing")
            return
        avg = self.dataset(path + "/average", "<f8", (E,), "1")
        lo = self.dataset(path + "/lo", "<f8", (E,), "1")
        hi = self.dataset(path + "/hi", "<f8", (E,), "1")
        runs = self.dataset(path + "/runs", "<i8", (E,), "1")
        inside = self.dataset(path + "/inside", "u1", (E,), "1")
        d = self.attr(g, "dof", I64)
        if d is not None and d != dof:
            self.bad(f"/{path}: dof {d}, expected {dof}")
        p = self.attr(g, "probability", F64)
        if p is not None and prob is not None and p != prob:
            self.bad(f"/{path}: probability {p} != /stats chi2_probability {prob}")
        frac = self.attr(g, "fraction_inside", F64)
        ewd = self.attr(g, "epochs_with_data", I64)
        tavg = self.attr(g, "time_average", F64)
        if any(x is None for x in (avg, lo, hi, runs, inside)):
            return
        both = np.isfinite(lo) & np.isfinite(hi)
        if np.any(lo[both] > hi[both]):
            self.bad(f"/{path}: lo > hi at {int(np.sum(lo[both] > hi[both]))} epochs")
        if np.any((inside != 0) & (inside != 1)):
            self.bad(f"/{path}/inside: values outside {{0, 1}}")
        if np.any(runs < 0) or (runs_ok is not None and np.any(runs > runs_ok)):
            self.bad(f"/{path}/runs: outside [0, runs_ok = {runs_ok}]")
        has = runs > 0
        if not np.array_equal(np.isfinite(avg), has) or not np.array_equal(both, has):
            self.bad(f"/{path}: average/lo/hi not finite exactly where runs > 0")
        if np.any(inside[~has] != 0):
            self.bad(f"/{path}/inside: 1 at epochs without runs")
        with np.errstate(invalid="ignore"):
            expect = (avg >= lo) & (avg <= hi)
        if not np.array_equal(inside[has] == 1, expect[has]):
            self.bad(f"/{path}/inside: disagrees with lo <= average <= hi")
        if ewd is not None and ewd != int(np.sum(has)):
            self.bad(f"/{path}: epochs_with_data {ewd} != epochs with runs > 0 ({int(np.sum(has))})")
        if frac is not None:
            want = np.mean(inside[has]) if np.any(has) else np.nan
            if not (np.isnan(frac) and np.isnan(want)) and not np.isclose(frac, want, rtol=1e-12, atol=1e-12):
                self.bad(f"/{path}: fraction_inside {frac} != {want}")
        if tavg is not None:
            want = np.mean(avg[has]) if np.any(has) else np.nan
            if not (np.isnan(tavg) and np.isnan(want)) and not np.isclose(tavg, want, rtol=1e-9, atol=0):
                self.bad(f"/{path}: time_average {tavg} != mean of the finite averages {want}")

    def stats(self, flts, a, status, n):
        g = self.f.get("stats")
        if g is None:
            if a["status"] in ("complete", "interrupted", "rerun"):
                self.bad(f"/stats: missing in a file with status '{a['status']}'")
            else:
                self.notes.append("/stats absent (status running: killed or still being written)")
            return {}
        counts = {k: self.attr(g, f"runs_{k}", U64) for k in ("ok", "diverged", "failed")}
        prob = self.attr(g, "chi2_probability", F64)
        if prob is not None and not 0 < prob < 1:
            self.bad(f"/stats: chi2_probability {prob} not in (0, 1)")
        if status is not None:
            for code, k in enumerate(("ok", "diverged", "failed")):
                if counts[k] is not None and counts[k] != np.sum(status == code):
                    self.bad(f"/stats: runs_{k} {counts[k]} != /runs/status == {code} count {int(np.sum(status == code))}")
        if n is not None and all(v is not None for v in counts.values()) and sum(counts.values()) != n:
            self.bad(f"/stats: runs_ok + runs_diverged + runs_failed = {sum(counts.values())} != runs_committed {n}")
        out = {}
        for flt in flts:
            out[flt] = self.filter_stats(f"stats/{flt}", flt, prob, counts["ok"])
        extra = sorted(set(k for k in g.keys() if isinstance(g[k], h5py.Group)) - set(flts))
        if extra:
            self.bad(f"/stats: filter groups {extra} with no /runs or /timeseries counterpart")
        return out

    def filter_stats(self, s, flt, prob, runs_ok):
        """Checks one filter's reductions under `s` (/stats/<filter> or /groups/<g>/<k>/<filter>);
        returns its t_s."""
        if s not in self.f:
            self.bad(f"/{s}: missing")
            return None
        t = self.dataset(s + "/t_s", "<f8", (None,), "s")
        E = None if t is None else t.shape[0]
        if t is not None and E and (np.any(~np.isfinite(t)) or np.any(np.diff(t) <= 0) or t[0] <= 0):
            self.bad(f"/{s}/t_s: not finite, positive and strictly increasing")
        runs = self.dataset(s + "/runs", "<i8", (E,), "1")
        if runs is not None and runs_ok is not None and (np.any(runs < 0) or np.any(runs > runs_ok)):
            self.bad(f"/{s}/runs: outside [0, runs_ok]")
        L = self.layout[flt]
        self.chi2(s + "/anees", E, L["states"], prob, runs_ok)
        for b, size, _ in L["blocks"]:
            self.chi2(s + f"/anees_block/{b}", E, size, prob, runs_ok)
        for ty, dim, _ in L["types"]:
            self.chi2(s + f"/anis/{ty}", E, dim, prob, runs_ok)
        for b, size, unit in L["blocks"]:
            rms = self.dataset(s + f"/rms/{b}", "<f8", (E, size), unit)
            self.dataset(s + f"/mean_error/{b}", "<f8", (E, size), unit)
            m3 = self.dataset(s + f"/mean_3sigma/{b}", "<f8", (E, size), unit)
            for name, x in (("rms", rms), ("mean_3sigma", m3)):
                if x is not None and np.any(x[np.isfinite(x)] < 0):
                    self.bad(f"/{s}/{name}/{b}: negative values")
        self.members(s, ("t_s", "runs", "anees", "anees_block", "anis", "rms", "mean_error", "mean_3sigma"))
        return t

    def groups(self, flts, a, status, n):
        """/groups/<grouping> and /runs/group/<grouping>."""
        rg = self.f.get("runs/group")
        g = self.f.get("groups")
        if g is None:
            if rg is not None and a["status"] in ("complete", "interrupted", "rerun"):
                self.bad("/groups: missing although /runs/group is present")
            return
        if rg is None:
            self.bad("/runs/group: missing although /groups is present")
        for name in g.keys():
            gg = g[name]
            self.attr(gg, "target", STR)
            method = self.attr(gg, "method", STR)
            self.attr(gg, "unit", STR)
            if method not in (None, "choice", "grid_values", "quantile_bins", "cell"):
                self.bad(f"/groups/{name}: method '{method}' unknown")
            label = self.dataset(f"groups/{name}/label", STR, (None,))
            G = None if label is None else label.shape[0]
            if method == "quantile_bins":
                self.dataset(f"groups/{name}/edges", "<f8", (None if G is None else G - 1,))
            elif method == "grid_values":
                self.dataset(f"groups/{name}/edges", "<f8", (G,))
            cnt = {k: self.dataset(f"groups/{name}/runs_{k}", "<i8", (G,), "1") for k in ("ok", "diverged", "failed")}
            col = self.f.get(f"runs/group/{name}")
            if not isinstance(col, h5py.Dataset):
                self.bad(f"/runs/group/{name}: missing")
                continue
            k_of = col[()] if n is None else col[:n]
            if G is not None and np.any((k_of < 0) | (k_of >= G)):
                self.bad(f"/runs/group/{name}: group indices outside [0, {G})")
            if status is not None and G is not None and len(k_of) == len(status):
                for code, kind in enumerate(("ok", "diverged", "failed")):
                    want = np.array([np.sum((k_of == k) & (status == code)) for k in range(G)])
                    if cnt[kind] is not None and not np.array_equal(cnt[kind], want):
                        self.bad(f"/groups/{name}/runs_{kind}: {cnt[kind].tolist()} != the /runs counts {want.tolist()}")
            prob = self.f["stats"].attrs.get("chi2_probability") if "stats" in self.f else None
            for k in range(G or 0):
                gk = f"groups/{name}/{k}"
                if gk not in self.f:
                    self.bad(f"/{gk}: missing")
                    continue
                self.attr(self.f[gk], "label", STR)
                ok = self.attr(self.f[gk], "runs_ok", U64)
                if cnt["ok"] is not None and ok is not None and ok != cnt["ok"][k]:
                    self.bad(f"/{gk}: runs_ok {ok} != runs_ok[{k}] {cnt['ok'][k]}")
                for flt in flts:
                    self.filter_stats(f"{gk}/{flt}", flt, prob, ok)
            self.members(f"groups/{name}", ("label", "edges", "runs_ok", "runs_diverged", "runs_failed")
                         + tuple(str(k) for k in range(G or 0)))
        extra = sorted(set(rg.keys()) - set(g.keys())) if rg is not None else []
        if extra:
            self.bad(f"/runs/group: groupings {extra} without a /groups entry")

    def state(self, a, status, index, kept):
        g = self.f.get("state")
        if not isinstance(g, h5py.Group):
            self.bad("/state: missing")
            return
        words = self.dataset("state/words", "<u8", (None,))
        ints = self.dataset("state/integers", "<i8", (None,))
        if words is not None and len(words) % 7 != 0:
            self.bad(f"/state/words: {len(words)} words, not a multiple of 7 (one ExactSum each)")
        if ints is not None and len(ints) >= 4:
            if status is not None and list(ints[:3]) != [int(np.sum(status == c)) for c in range(3)]:
                self.bad(f"/state/integers: status counts {list(ints[:3])} disagree with /runs/status")
            for flt, R in kept.items():
                if R is not None and ints[3] != R:
                    self.bad(f"/state/integers: series rows {ints[3]} != /timeseries/{flt} rows {R}")
        if index is not None and len(index) > 0 and a["run_first"] is not None:
            if int(index[0]) != a["run_first"] or int(index[-1]) != a["run_last"]:
                self.bad(f"/: run_first/run_last {a['run_first']}/{a['run_last']} != /runs/index ends "
                         f"{int(index[0])}/{int(index[-1])}")
            if np.any(np.diff(index.astype(np.int64)) <= 0):
                self.bad("/runs/index: not strictly increasing")

    def campaign_egi_mode(self, a):
        """'loosely_coupled' / 'statistical' from the campaign text and overrides, None if unknown."""
        try:
            import tomllib
        except ImportError:
            return None
        mode = None
        try:
            doc = tomllib.loads(a["campaign_toml"] or "")
            mode = doc.get("sensors", {}).get("egi", {}).get("mode")
        except (tomllib.TOMLDecodeError, AttributeError):
            return None
        for line in (a["campaign_overrides"] or "").splitlines():
            key, _, value = line.partition("=")
            if key.strip() == "sensors.egi.mode":
                mode = value.strip().strip('"')
        return mode or "statistical"

    def campaign_outages(self, a):
        """The number of [[scenario.outages]] of the campaign text and overrides, None if unknown."""
        try:
            import tomllib
        except ImportError:
            return None
        try:
            count = len(tomllib.loads(a["campaign_toml"] or "").get("scenario", {}).get("outages", []))
            for line in (a["campaign_overrides"] or "").splitlines():
                if line.partition("=")[0].strip() == "scenario.outages":
                    count = len(tomllib.loads("x = " + line.partition("=")[2])["x"])
        except (tomllib.TOMLDecodeError, AttributeError, TypeError):
            return None
        return count

    def run(self):
        a = self.root()
        n, lenient = self.row_count(a)
        self.layout = self.layouts()
        self.outages = self.campaign_outages(a)
        status, rows = self.runs(a, n, lenient)
        index = self.f["runs/index"][()] if isinstance(self.f.get("runs/index"), h5py.Dataset) else None
        if index is not None and n is not None:
            index = index[:n]
        flts = list(self.layout)
        mode = self.campaign_egi_mode(a)
        if mode is not None and ("egi" in flts) != (mode == "loosely_coupled"):
            self.notes.append(f"EGI mode from the campaign text looks like '{mode}' but the egi filter group is "
                              f"{'present' if 'egi' in flts else 'absent'} (check the campaign)")
        run_rows = {}
        kept = {}
        series = {}
        for flt in flts:
            run_rows.update(self.run_metrics(flt, n, lenient))
            r = self.timeseries(flt, a, n, index)
            if r is not None:
                kept[flt], _, series[flt] = r
        if len(set(rows.values()) | set(run_rows.values())) > 1:
            self.bad(f"per-run datasets differ in row count: {sorted(set(rows.values()) | set(run_rows.values()))}")
        stat_t = self.stats(flts, a, status, n)
        self.groups(flts, a, status, n)
        for flt in flts:
            t, e = series.get(flt), stat_t.get(flt)
            if a["series"] == "record" and t is not None and e is not None and not np.array_equal(t, e):
                self.bad(f"/timeseries/{flt}/t_s ({len(t)}) differs from /stats/{flt}/t_s ({len(e)}) in a record-series file")
        if a["series"] == "record":
            self.state(a, status, index, kept)
        for top in ("runs", "timing", "timeseries", "stats"):
            self.units_everywhere(top)
        self.members("/", ("runs", "timing", "timeseries", "stats", "state", "layout", "groups"))
        summary = {
            "status": a["status"], "series": a["series"], "runs": n, "filters": flts,
            "kept": kept, "epochs": {f: (None if t is None else len(t)) for f, t in series.items()},
            "stats_epochs": {f: (None if t is None else len(t)) for f, t in stat_t.items()},
        }
        return summary


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("results", help="campaign results file (HDF5) from `navmc run`")
    args = ap.parse_args()
    try:
        f = h5py.File(args.results, "r")
    except OSError as e:
        print(f"{args.results}: cannot open as HDF5: {e}")
        return 1
    with f:
        c = Checker(f)
        try:
            s = c.run()
        except Exception as e:  # a layout so broken that a check itself failed: still a failure
            c.bad(f"checker stopped: {type(e).__name__}: {e}")
            s = None
    for note in c.notes:
        print(f"note: {note}")
    if c.problems:
        print(f"{args.results}: {len(c.problems)} layout problem(s):")
        for p in c.problems:
            print(f"  - {p}")
        return 1
    kept = ", ".join(f"{k} {v} x {s['epochs'].get(k)}" for k, v in s["kept"].items())
    stats = ", ".join(f"{k} {v}" for k, v in s["stats_epochs"].items()) or "none"
    print(f"layout OK: {args.results}: status {s['status']}, series {s['series']}, {s['runs']} runs, "
          f"filters {'+'.join(s['filters'])}, time series (runs x epochs) {kept}, stats epochs {stats}, "
          f"{c.datasets_checked} datasets checked")
    return 0


if __name__ == "__main__":
    sys.exit(main())
