#!/usr/bin/python3
"""A running campaign's results: a second writer is refused and changes nothing; readers see
the committed runs at any moment.

    second_writer_test.py NAVMC CAMPAIGN.toml WORKDIR

While a campaign runs (stopped with SIGSTOP at a moment it has committed segments, so that
nothing moves while we look, then continued):
- `navmc run … --overwrite`, `… --resume` and another campaign into the same output exit 2
  naming the output and the process writing it; the segments folder is unchanged (every
  committed segment still there, same bytes);
- `navmc summarize OUT` reads the committed runs (status running, N of R runs) and h5py opens
  a committed segment;
- the campaign then completes: its file equals an uninterrupted run of the same command.
"""
import glob
import hashlib
import os
import signal
import subprocess
import sys
import time

import h5py

from h5compare import differences

RUNS = 400


def command(navmc, campaign, out, *extra):
    return [navmc, "run", campaign, "-o", out, "--runs", str(RUNS), "--set", "scenario.duration_s=10",
            "--checkpoint-runs", "16", "-j", "2", "-q", *extra]


def snapshot(folder):
    out = {}
    for p in sorted(glob.glob(os.path.join(folder, "seg-*.h5"))):
        with open(p, "rb") as f:
            out[os.path.basename(p)] = hashlib.sha256(f.read()).hexdigest()
    return out




def main():
    navmc, campaign, work = sys.argv[1:4]
    out, whole = os.path.join(work, "running.h5"), os.path.join(work, "whole.h5")
    folder = out + ".segments"
    problems = []
    p = subprocess.Popen(command(navmc, campaign, out))
    deadline = time.monotonic() + 60
    while p.poll() is None and time.monotonic() < deadline and len(glob.glob(os.path.join(folder, "seg-*.h5"))) < 2:
        time.sleep(0.002)
    p.send_signal(signal.SIGSTOP)
    try:
        before = snapshot(folder)
        print(f"campaign stopped with {len(before)} committed segments")
        if len(before) < 2:
            problems.append("the campaign did not commit two segments in time")
        attempts = (("--overwrite", command(navmc, campaign, out, "--overwrite")),
                    ("--resume", command(navmc, campaign, out, "--resume")),
                    ("another campaign --overwrite", command(navmc, campaign, out, "--overwrite", "--seed", "5")))
        for label, cmd in attempts:
            r = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
            err = r.stderr.strip()
            print(f"{label}: exit {r.returncode}: {err}")
            if r.returncode != 2 or out not in err or f"pid {p.pid}" not in err:
                problems.append(f"{label}: exit {r.returncode}, expected 2 naming {out} and pid {p.pid}: {err}")
            if snapshot(folder) != before:
                problems.append(f"{label}: the running campaign's segments changed")
            if os.path.exists(out):
                problems.append(f"{label}: {out} appeared")
        s = subprocess.run([navmc, "summarize", out], capture_output=True, text=True, timeout=60)
        first = s.stdout.splitlines()[0] if s.stdout else ""
        print(f"summarize while running: exit {s.returncode}: {first}")
        if s.returncode != 0 or "status running" not in first or f"of {RUNS} runs" not in first:
            problems.append(f"summarize of a running campaign: exit {s.returncode}: {first} {s.stderr.strip()}")
        seg = sorted(glob.glob(os.path.join(folder, "seg-*.h5")))[0]
        with h5py.File(seg, "r") as f:
            n = f["runs/index"].shape[0]
            print(f"h5py reads {os.path.basename(seg)}: {n} runs, status {f.attrs['status']}")
    finally:
        p.send_signal(signal.SIGCONT)
    rc = p.wait()
    if rc != 0:
        problems.append(f"the running campaign exited {rc}")
    subprocess.run(command(navmc, campaign, whole), check=True)
    bad, _ = differences(whole, out, ("runs", "stats", "timeseries"))
    problems += [f"the campaign that was disturbed differs from an undisturbed one: {b}" for b in bad[:4]]
    if problems:
        print(f"{len(problems)} PROBLEM(S):\n  " + "\n  ".join(problems))
        return 1
    print("second writers refused without a change; readers saw the committed runs; the campaign completed equal")
    return 0


if __name__ == "__main__":
    sys.exit(main())
