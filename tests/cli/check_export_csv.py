#!/usr/bin/python3
"""`navmc export FILE --csv` against the file itself, read with the csv module only (no pandas):

- one header line, `NAME [UNIT]` for numbers (UNIT the dataset's `units`), the bare NAME for
  strings; NAME the path below /runs (or timing/...), "[k]" per component of a vector;
- the columns are exactly every dataset under /runs (recursively) and /timing, each component
  once, /runs/index first;
- one row per committed run (runs_committed, not the rows a killed file may hold past it), in
  /runs/index order;
- every value equal to the HDF5 value bit for bit (floats through float(), NaN as "nan"),
  integers exactly, strings exactly (CSV quoting undone by the csv module).

usage: check_export_csv.py CSV RESULTS.h5 [MIN_COLUMNS]
"""
import csv
import struct
import sys

import h5py
import numpy as np


def expected_columns(f, runs):
    cols = []

    def visit_in(top):
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                cols.append((top, name, obj))
        f[top].visititems(visit)
    visit_in("runs")
    if "timing" in f:
        visit_in("timing")
    cols.sort(key=lambda c: (c[0] != "runs" or c[1] != "index", c[0] != "runs", c[1]))
    out = []
    for top, name, ds in cols:
        label = name if top == "runs" else f"{top}/{name}"
        is_str = h5py.check_string_dtype(ds.dtype) is not None
        data = ds.asstr()[:runs] if is_str else ds[:runs]
        inner = ds.shape[1:]
        comps = [()] if not inner else list(np.ndindex(*inner))
        for comp in comps:
            suffix = "".join(f"[{i}]" for i in comp)
            header = label + suffix + ("" if is_str else f" [{ds.attrs.get('units', '1')}]")
            values = [row[comp] if comp else row for row in data]
            out.append((header, ds.dtype, is_str, values))
    return out


def bits(x):
    return struct.pack("<d", float(x))


def main():
    csv_path, h5_path = sys.argv[1:3]
    min_columns = int(sys.argv[3]) if len(sys.argv) > 3 else 1
    with h5py.File(h5_path, "r") as f, open(csv_path, newline="", encoding="utf-8") as fh:
        runs = int(f.attrs["runs_committed"])
        expect = expected_columns(f, runs)
        rows = list(csv.reader(fh))
    problems = []
    header, body = rows[0], rows[1:]
    if header != [e[0] for e in expect]:
        problems.append(f"header differs: {sorted(set(header) ^ set(e[0] for e in expect))[:6]}")
    if len(header) < min_columns:
        problems.append(f"{len(header)} columns, expected at least {min_columns}")
    if len(body) != runs:
        problems.append(f"{len(body)} rows, expected runs_committed = {runs}")
    if any(len(r) != len(header) for r in body):
        problems.append("a row has a different number of fields than the header")
    checked = 0
    if not problems:
        for j, (name, dtype, is_str, values) in enumerate(expect):
            for i, v in enumerate(values):
                text = body[i][j]
                if is_str:
                    ok = text == v
                elif dtype.kind == "f":
                    ok = bits(float(text)) == bits(v) if not np.isnan(v) else text == "nan"
                else:
                    ok = int(text) == int(v)
                if not ok:
                    problems.append(f"row {i} column {name}: CSV {text!r} != HDF5 {v!r}")
                checked += 1
    if [int(r[0]) for r in body] != list(range(runs)) and not problems:
        problems.append("rows are not in /runs/index order")
    if problems:
        print("\n".join(problems[:20]))
        return 1
    print(f"export OK: {len(body)} rows x {len(header)} columns, {checked} values equal to {h5_path} bit for bit")
    return 0


if __name__ == "__main__":
    sys.exit(main())
