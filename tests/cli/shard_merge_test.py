#!/usr/bin/python3
"""Shards merged equal one machine's file, bit for bit; merge refuses what it cannot trust.

    shard_merge_test.py NAVMC CAMPAIGN.toml WORKDIR

A grouped campaign (imu_grade_sweep: Latin hypercube over the grade, /groups per grade, series
of the first 10 runs spread over several shards):
- -j 1 equals -j 2;
- `--shard i/N` for N = 1, 2, 3, 7, then `navmc merge`: /runs, /stats, /groups, /timeseries
  equal the single run's;
- merge refuses (exit 2, naming them) missing runs, duplicated runs, a shard of another seed;
- `navmc status` on two of three shards names the missing runs; `--runs-only` those runs and a
  merge of the three equals the single run;
- a shard's output says `partial`, never `complete`.
"""
import os
import subprocess
import sys

import h5py

from h5compare import differences

RUNS = 42


def base(navmc, campaign, out, *extra):
    return [navmc, "run", campaign, "-o", out, "--runs", str(RUNS), "--set", "record.full_timeseries_runs=10",
            "-q", "--overwrite", *extra]








def main():
    navmc, campaign, work = sys.argv[1:4]
    problems = []
    p = lambda name: os.path.join(work, name)  # noqa: E731
    subprocess.run(base(navmc, campaign, p("whole.h5"), "-j", "2"), check=True)
    subprocess.run(base(navmc, campaign, p("j1.h5"), "-j", "1"), check=True)
    bad, n = differences(p("whole.h5"), p("j1.h5"))
    problems += [f"-j 1 vs -j 2: {b}" for b in bad]
    print(f"-j 1 vs -j 2: {n - len(bad)} of {n} datasets identical")
    with h5py.File(p("whole.h5"), "r") as f:
        if "groups" not in f:
            problems.append("the campaign has no /groups: the test would not cover them")

    for N in (1, 2, 3, 7):
        parts = []
        for i in range(N):
            out = p(f"s{N}_{i}.h5")
            subprocess.run(base(navmc, campaign, out, "--shard", f"{i}/{N}", "-j", "2"), check=True)
            with h5py.File(out, "r") as f:
                status = f.attrs["status"]
            want = "complete" if N == 1 else "partial"
            if status != want:
                problems.append(f"shard {i}/{N}: status {status}, expected {want}")
            parts.append(out)
        merged = p(f"m{N}.h5")
        subprocess.run([navmc, "merge", merged, *parts, "--overwrite", "-q"], check=True)
        bad, n = differences(p("whole.h5"), merged)
        problems += [f"N = {N}: {b}" for b in bad]
        print(f"--shard i/{N} then merge: {n - len(bad)} of {n} datasets identical to the single run")

    def refused(args, words, what):
        r = subprocess.run([navmc, "merge", p("bad.h5"), *args, "--overwrite"], capture_output=True, text=True)
        ok = r.returncode == 2 and all(w in r.stderr for w in words) and not os.path.exists(p("bad.h5"))
        print(f"merge {what}: exit {r.returncode}: {r.stderr.strip()}")
        if not ok:
            problems.append(f"merge {what}: exit {r.returncode}, expected 2 naming {words}: {r.stderr.strip()}")

    refused([p("s3_0.h5"), p("s3_1.h5")], ["28-41", "missing"], "with a shard missing")
    refused([p("s3_0.h5"), p("s3_1.h5"), p("s3_2.h5"), p("s7_0.h5")], ["0-5", "more than one"], "with runs twice")
    subprocess.run(base(navmc, campaign, p("seed8.h5"), "--shard", "2/3", "--seed", "8", "-j", "2"), check=True)
    refused([p("s3_0.h5"), p("s3_1.h5"), p("seed8.h5")], ["seed8.h5", "another campaign"], "with a shard of another seed")

    st = subprocess.run([navmc, "status", p("s3_0.h5"), p("s3_1.h5")], capture_output=True, text=True)
    print(st.stdout.strip())
    if st.returncode != 0 or "missing        14: 28-41" not in st.stdout:
        problems.append(f"status did not name the missing runs 28-41: {st.stdout}")
    subprocess.run(base(navmc, campaign, p("more.h5"), "--runs-only", "28-41", "-j", "2"), check=True)
    subprocess.run([navmc, "merge", p("m_more.h5"), p("s3_0.h5"), p("s3_1.h5"), p("more.h5"), "--overwrite", "-q"],
                   check=True)
    bad, n = differences(p("whole.h5"), p("m_more.h5"))
    problems += [f"status + --runs-only + merge: {b}" for b in bad]
    print(f"two shards + --runs-only of the missing + merge: {n - len(bad)} of {n} datasets identical")

    if problems:
        print(f"{len(problems)} PROBLEM(S):\n  " + "\n  ".join(problems[:20]))
        return 1
    print("shards merged equal the single run; merge refuses missing, duplicated and foreign runs")
    return 0


if __name__ == "__main__":
    sys.exit(main())
