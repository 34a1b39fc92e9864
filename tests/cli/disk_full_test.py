#!/usr/bin/python3
"""A full disk (a file-size limit: what ENOSPC/EFBIG does to a write) at a segment and at the
final assembly: exit 1 with one line naming the results file and the reason, no crash at exit,
the committed segments intact (navmc status reads them), and --resume without the limit
completes the campaign to the uninterrupted file, bit for bit.

    disk_full_test.py NAVMC CAMPAIGN.toml WORKDIR
"""
import os
import resource
import subprocess
import sys

from h5compare import differences

RUNS = 160


def command(navmc, campaign, out, *extra):
    return [navmc, "run", campaign, "-o", out, "--runs", str(RUNS), "--set", "scenario.duration_s=10",
            "-j", "2", "-q", *extra]


def limited(kib):
    def set_limit():
        resource.setrlimit(resource.RLIMIT_FSIZE, (kib * 1024, kib * 1024))
    return set_limit






def main():
    navmc, campaign, work = sys.argv[1:4]
    whole = os.path.join(work, "whole.h5")
    subprocess.run(command(navmc, campaign, whole, "--overwrite"), check=True)
    size = os.path.getsize(whole) // 1024
    problems = []
    # at the assembly: small segments (8 runs) fit, the compressed whole file does not; at a
    # segment: one segment of every run (uncompressed) does not fit.
    for label, kib, extra, says in (("final assembly", size - 64, ["--checkpoint-runs", "8"], "cannot assemble"),
                                    ("a segment", size // 3, ["--checkpoint-runs", "1000", "--checkpoint-seconds", "1000"],
                                     f"cannot commit runs 0-{RUNS - 1}")):
        out = os.path.join(work, f"full_{len(extra)}.h5")
        r = subprocess.run(command(navmc, campaign, out, *extra), capture_output=True, text=True,
                           preexec_fn=limited(kib))
        err = r.stderr.strip()
        print(f"limit {kib} KiB ({label}): exit {r.returncode}: {err}")
        if r.returncode != 1 or "File too large" not in err or not err.startswith(f"navmc: error: {out}: {says}"):
            problems.append(f"{label}: exit {r.returncode}, expected 1 with one line naming {out}: {err}")
        if len(err.splitlines()) != 1 or any(w in err.lower() for w in ("segmentation", "hdf5-diag", "infinite loop")):
            problems.append(f"{label}: more than one clear line: {err}")
        if os.path.exists(out):
            problems.append(f"{label}: {out} exists after the failure")
        st = subprocess.run([navmc, "status", out], capture_output=True, text=True)
        print("  " + st.stdout.strip().replace("\n", "\n  "))
        if st.returncode != 0:
            problems.append(f"{label}: navmc status on the committed segments: exit {st.returncode} {st.stderr}")
        if label == "final assembly" and f"present        {RUNS}" not in st.stdout:
            problems.append(f"{label}: not every run was committed before the assembly failed")
        rr = subprocess.run(command(navmc, campaign, out, *extra, "--resume"), capture_output=True, text=True)
        if rr.returncode != 0:
            problems.append(f"{label}: --resume after freeing space: exit {rr.returncode}: {rr.stderr.strip()}")
        elif differences(whole, out, ("runs", "stats", "timeseries"))[0]:
            problems.append(f"{label}: the resumed file differs from the uninterrupted one")
        else:
            print("  --resume without the limit: equal to the uninterrupted file")
    if problems:
        print(f"{len(problems)} PROBLEM(S):\n  " + "\n  ".join(problems))
        return 1
    print("a full disk ends the campaign with one clear line; the committed runs survive and --resume completes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
