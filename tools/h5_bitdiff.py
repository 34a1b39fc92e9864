#!/usr/bin/python3
"""Compares two navmc results files dataset by dataset, bit for bit (float64 as its 64 bits,
so NaN payloads and signed zeros count), and every attribute, ignoring the groups that differ
by nature between any two runs of one campaign (/timing: wall clock; /layout: descriptive;
/checkpoint: written at wall-clock-dependent moments) and the root attributes (creation time).

    /usr/bin/python3 tools/h5_bitdiff.py A.h5 B.h5

Prints each dataset or attribute present on one side only ("only in a|b"), each that differs,
and a last line "compared N objects; D differences". Exits 0 if nothing differs, 1 otherwise.
"""
import sys

import h5py
import numpy as np

SKIP = ("timing", "layout", "checkpoint")


def objects(f):
    out = {}

    def visit(name, obj):
        if name.split("/")[0] not in SKIP:
            out[name] = obj
    f.visititems(visit)
    return out


def same_array(x, y):
    if x.shape != y.shape or x.dtype != y.dtype:
        return False
    if x.dtype == np.float64:
        return np.array_equal(x.view(np.uint64), y.view(np.uint64))
    return np.array_equal(x, y)


def main():
    if len(sys.argv) != 3:
        print(__doc__)
        return 2
    a, b = h5py.File(sys.argv[1], "r"), h5py.File(sys.argv[2], "r")
    ia, ib = objects(a), objects(b)
    bad = 0
    for k in sorted(set(ia) | set(ib)):
        if k not in ia or k not in ib:
            print("only in", "a" if k in ia else "b", k)
            bad += 1
            continue
        x, y = ia[k], ib[k]
        if isinstance(x, h5py.Dataset) and not same_array(np.asarray(x[()]), np.asarray(y[()])):
            print("differs", k, x.shape, y.shape)
            bad += 1
        for at in sorted(set(x.attrs) | set(y.attrs)):
            if at not in x.attrs or at not in y.attrs:
                print("attribute only in", "a" if at in x.attrs else "b", k, at)
                bad += 1
            elif not same_array(np.asarray(x.attrs[at]), np.asarray(y.attrs[at])):
                print("attribute differs", k, at)
                bad += 1
    print(f"compared {len(ia)} objects; {bad} differences")
    return 0 if bad == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
