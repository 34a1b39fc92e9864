"""Bit-for-bit comparison of results files for the CLI tests (imported, not run).

datasets(f, group) reads every dataset below a group; same(a, b) compares two arrays bit for
bit (floats by their bytes, so NaN equals the same NaN; strings by value); differences(x, y,
groups) lists what differs between two files' groups.
"""
import h5py
import numpy as np

GROUPS = ("runs", "stats", "timeseries", "groups")


def datasets(f, group):
    out = {}
    if group in f:
        f[group].visititems(lambda n, o: out.__setitem__(group + "/" + n, o[()]) if isinstance(o, h5py.Dataset) else None)
    return out


def same(a, b):
    if a.dtype != b.dtype or a.shape != b.shape:
        return False
    return a.tobytes() == b.tobytes() if a.dtype.kind == "f" else np.array_equal(a, b)


def differences(x, y, groups=GROUPS):
    """(what differs, datasets compared) between files x and y, over `groups`."""
    bad, n = [], 0
    with h5py.File(x, "r") as a, h5py.File(y, "r") as b:
        for g in groups:
            da, db = datasets(a, g), datasets(b, g)
            n += len(da)
            if sorted(da) != sorted(db):
                bad.append(f"/{g}: dataset lists differ: {sorted(set(da) ^ set(db))[:4]}")
            bad += [f"{k} differs" for k in sorted(set(da) & set(db)) if not same(da[k], db[k])]
    return bad, n
