#!/usr/bin/python3
"""Ctrl-C (SIGINT) during `navmc run` with --runs, --seed and --set overrides: the printed
resume hint repeats every one of them (shell-quoted), and running the hint as printed
completes the file to equal an uninterrupted run of the same command bit for bit.

The signal is sent as soon as the results' segments folder exists (navmc installs its handler
before it creates it), long before the campaign's runs can finish; no timing is retried.

usage: sigint_hint_test.py NAVMC CAMPAIGN.toml WORKDIR
"""
import os
import re
import shlex
import signal
import subprocess
import sys
import time

import h5py
import numpy as np

OVERRIDES = ["--runs", "60", "--seed", "7", "--set", "scenario.duration_s=10",
             "--set", "record.timeseries_rate_hz = 1",  # a space: the hint must quote it
             "--set", "sensors.radar_imu.grade=tactical_rlg"]


def datasets(f, group):
    out = {}
    f[group].visititems(lambda n, o: out.__setitem__(group + "/" + n, o[()]) if isinstance(o, h5py.Dataset) else None)
    return out


def main():
    navmc, campaign, work = sys.argv[1:4]
    stopped, whole = os.path.join(work, "stopped.h5"), os.path.join(work, "whole.h5")
    for p in (stopped, whole):
        if os.path.exists(p):
            os.remove(p)
    cmd = [navmc, "run", campaign, "-o", stopped, *OVERRIDES, "-j", "2", "--checkpoint-runs", "4", "--no-summary"]
    p = subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 30
    while not os.path.isdir(stopped + ".segments") and p.poll() is None and time.monotonic() < deadline:
        time.sleep(0.001)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate()
    print(err.strip())
    if p.returncode != 130:
        print(f"exit {p.returncode}, expected 130 (interrupted)")
        return 1
    m = re.search(r"complete it with: (.*)$", err, re.M)
    if not m:
        print("no resume hint")
        return 1
    hint = shlex.split(m.group(1))
    expected = ["navmc", "run", campaign, "-o", stopped, *OVERRIDES, "--resume"]
    if hint != expected:
        print(f"hint {hint}\n  != {expected}")
        return 1
    subprocess.run([navmc, *hint[1:], "-q"], check=True)
    subprocess.run([navmc, "run", campaign, "-o", whole, *OVERRIDES, "-q"], check=True)
    with h5py.File(whole, "r") as a, h5py.File(stopped, "r") as b:
        if b.attrs["status"] != "complete":
            print(f"status after the hint: {b.attrs['status']}")
            return 1
        for group in ("runs", "stats", "timeseries"):
            da, db = datasets(a, group), datasets(b, group)
            bad = [k for k in da if k not in db or da[k].tobytes() != db[k].tobytes()
                   and not (da[k].dtype.kind == "O" and np.array_equal(da[k], db[k]))]
            if bad or sorted(da) != sorted(db):
                print(f"/{group} differs after the hint's resume: {bad[:5]}")
                return 1
    print("SIGINT hint repeats every override; running it resumes to the uninterrupted file")
    return 0


if __name__ == "__main__":
    sys.exit(main())
