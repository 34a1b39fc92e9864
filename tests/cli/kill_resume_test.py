#!/usr/bin/python3
"""Crash consistency of a campaign's results: kill it, then --resume, and the results equal an
uninterrupted run's bit for bit; no file ever says `complete` unless it is. No kill is retried:
every trial must pass, wherever it lands.

    kill_resume_test.py NAVMC CAMPAIGN.toml WORKDIR random [--trials N] [--seed S]
    kill_resume_test.py NAVMC CAMPAIGN.toml WORKDIR sweep --shim LIB.so [--every K] [--torn] [--runs R]
    kill_resume_test.py NAVMC CAMPAIGN.toml WORKDIR sigint

random: kill -9 at N seeded random instants of the campaign's run time (0 … 1.1 × the
uninterrupted wall time, so some land before the first segment, in checkpoints, in the final
assembly and after the end).
sweep: with an LD_PRELOAD shim (tests/support/kill_at_write.cpp) that counts the calls changing
files (write, pwrite, ftruncate, fsync, rename), kill just before the K-th of them for every K
(or every K-th with --every), through every checkpoint and the final assembly; --torn writes
half of the K-th write first.
sigint: SIGINT partway: exit 130, an `interrupted` file holding every run done, with /stats;
--resume then completes it.

After each kill: if the results file exists it must be whole and, if `complete`, equal the
uninterrupted file; `navmc summarize` must read whatever is committed (exit 0, or exit 2 when
nothing is); then `--resume` must exit 0 (or 2 with "nothing to resume" when the kill came
before anything was written) and give the uninterrupted file. Prints the counts per outcome.
"""
import argparse
import os
import random
import shutil
import signal
import subprocess
import sys
import time

import h5py

from h5compare import differences as compare

RUNS = 96


def command(navmc, campaign, out, *extra):
    return [navmc, "run", campaign, "-o", out, "--runs", str(RUNS), "--set", "scenario.duration_s=10",
            "--set", "record.full_timeseries_runs=30", "--checkpoint-runs", "8", "-j", "2", "-q", *extra]








def differences(whole, other):
    return compare(whole, other)[0]


def clean(out):
    if os.path.exists(out):
        os.remove(out)
    shutil.rmtree(out + ".segments", ignore_errors=True)


class Trials:
    def __init__(self, navmc, campaign, work):
        self.navmc, self.campaign, self.work = navmc, campaign, work
        self.whole = os.path.join(work, "whole.h5")
        self.out = os.path.join(work, "killed.h5")
        self.counts = {}
        self.failures = []

    def uninterrupted(self, env=None):
        clean(self.whole)
        t0 = time.monotonic()
        subprocess.run(command(self.navmc, self.campaign, self.whole), check=True, env=env)
        return time.monotonic() - t0

    def judge(self, label):
        """After a kill: check what is on disk, resume, compare. Returns the outcome's name."""
        out, seg = self.out, self.out + ".segments"
        if os.path.exists(out):
            try:
                with h5py.File(out, "r") as f:
                    status = f.attrs["status"]
            except OSError as e:
                self.failures.append(f"{label}: {out} exists but cannot be read: {e}")
                return "unreadable file"
            if status == "complete":
                bad = differences(self.whole, out)
                if bad:
                    self.failures.append(f"{label}: a file that says complete differs: {bad[:3]}")
                    return "false complete"
        s = subprocess.run([self.navmc, "summarize", out], capture_output=True, text=True)
        if s.returncode not in (0, 2) or (s.returncode == 2 and os.path.exists(out)):
            self.failures.append(f"{label}: summarize exit {s.returncode}: {s.stderr.strip()[-300:]}")
            return "summarize failed"
        nothing = not os.path.exists(out) and not os.path.isdir(seg)
        r = subprocess.run(command(self.navmc, self.campaign, out, "--resume"), capture_output=True, text=True)
        if nothing:
            if r.returncode == 2 and "nothing to resume" in r.stderr:
                return "killed before any output"
            self.failures.append(f"{label}: nothing on disk, but --resume gave exit {r.returncode}: {r.stderr.strip()}")
            return "resume misbehaved"
        if r.returncode != 0:
            self.failures.append(f"{label}: --resume exit {r.returncode}: {r.stderr.strip()[-400:]}")
            return "resume failed"
        bad = differences(self.whole, out)
        if bad:
            self.failures.append(f"{label}: resumed file differs: {bad[:3]}")
            return "resumed differs"
        if os.path.isdir(seg):
            self.failures.append(f"{label}: the segments folder remains after the campaign completed")
            return "folder left"
        return "resumed equal"

    def count(self, outcome):
        self.counts[outcome] = self.counts.get(outcome, 0) + 1

    def random(self, trials, seed):
        full = self.uninterrupted()
        print(f"uninterrupted: {RUNS} runs in {full:.2f} s")
        rng = random.Random(seed)
        for i in range(trials):
            clean(self.out)
            at = rng.uniform(0.0, 1.1) * full
            p = subprocess.Popen(command(self.navmc, self.campaign, self.out))
            time.sleep(at)
            finished = p.poll() is not None
            p.send_signal(signal.SIGKILL)
            p.wait()
            if finished:
                self.count("finished before the kill")
                continue
            outcome = self.judge(f"trial {i} (kill at {at:.3f} s)")
            self.count(outcome)
            print(f"trial {i}: kill at {at:.3f} s: {outcome}", flush=True)

    def sweep(self, shim, every, torn):
        tally = os.path.join(self.work, "writes")
        env = dict(os.environ, LD_PRELOAD=shim, NAVMC_COUNT_WRITES=tally)
        full = self.uninterrupted(env)
        with open(tally) as f:
            total = int(f.read())
        print(f"uninterrupted: {RUNS} runs in {full:.2f} s, {total} calls that change files")
        if total < 50:
            self.failures.append(f"the shim counted only {total} calls: is it loaded?")
            return
        for k in range(1, total + 1, every):
            clean(self.out)
            kenv = dict(os.environ, LD_PRELOAD=shim, NAVMC_KILL_AT_WRITE=str(k), NAVMC_KILL_TORN="1" if torn else "0")
            r = subprocess.run(command(self.navmc, self.campaign, self.out), env=kenv, capture_output=True)
            if r.returncode != -signal.SIGKILL:
                self.failures.append(f"call {k}: not killed (exit {r.returncode}): {r.stderr.decode()[-200:]}")
                continue
            outcome = self.judge(f"kill at call {k} of {total}")
            self.count(outcome)
            if k % (50 * every) == 1 or outcome != "resumed equal":
                print(f"kill at call {k}: {outcome}", flush=True)

    def sigint(self):
        full = self.uninterrupted()
        clean(self.out)
        p = subprocess.Popen(command(self.navmc, self.campaign, self.out))
        deadline = time.monotonic() + 30
        seg = self.out + ".segments"
        # After the first committed segment, long before the end (RUNS runs at 8 per segment).
        while p.poll() is None and time.monotonic() < deadline and not (
                os.path.isdir(seg) and any(n.startswith("seg-") for n in os.listdir(seg))):
            time.sleep(0.001)
        p.send_signal(signal.SIGINT)
        rc = p.wait()
        with h5py.File(self.out, "r") as f:
            status, committed = f.attrs["status"], int(f.attrs["runs_committed"])
            rows, has_stats = f["runs/index"].shape[0], "stats" in f
        print(f"SIGINT after the first segment ({full:.2f} s uninterrupted): exit {rc}, status {status}, "
              f"{committed} runs, {rows} rows, /stats {has_stats}")
        if rc != 130 or status != "interrupted" or committed != rows or not has_stats or not 0 < committed < RUNS:
            self.failures.append("SIGINT did not stop the campaign cleanly")
            return
        subprocess.run(command(self.navmc, self.campaign, self.out, "--resume"), check=True)
        bad = differences(self.whole, self.out)
        if bad:
            self.failures.append(f"after SIGINT and --resume: {bad[:3]}")
        self.count("interrupted, resumed equal")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("navmc")
    ap.add_argument("campaign")
    ap.add_argument("work")
    ap.add_argument("mode", choices=("random", "sweep", "sigint"))
    ap.add_argument("--trials", type=int, default=6)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--shim")
    ap.add_argument("--every", type=int, default=1)
    ap.add_argument("--torn", action="store_true")
    ap.add_argument("--runs", type=int, default=RUNS, help="runs of the test campaign (8 per segment)")
    a = ap.parse_args()
    globals()["RUNS"] = a.runs
    os.makedirs(a.work, exist_ok=True)
    t = Trials(a.navmc, a.campaign, a.work)
    if a.mode == "random":
        t.random(a.trials, a.seed)
    elif a.mode == "sweep":
        if not a.shim:
            ap.error("sweep needs --shim")
        t.sweep(a.shim, a.every, a.torn)
    else:
        t.sigint()
    print("outcomes: " + ", ".join(f"{k} {v}" for k, v in sorted(t.counts.items())))
    if t.failures:
        print(f"{len(t.failures)} FAILURE(S):\n  " + "\n  ".join(t.failures))
        return 1
    print("every kill resumed to the uninterrupted results; no file said complete unless it was")
    return 0


if __name__ == "__main__":
    sys.exit(main())
