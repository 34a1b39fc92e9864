#!/usr/bin/env python3
"""Golden traces: `navmc summarize --json` of small seeded campaigns, committed as text.

Every number navmc prints in a summary is reproduced bit for bit by a build of the same code
(integer simulation time, counter-based random streams, no FMA, 17 significant digits in the
JSON), so a golden trace fails on any numeric change at all. A physics or filter change that
moves numbers on purpose shows up as a diff of these files in review:

    /usr/bin/python3 tests/golden/check_golden.py build/tools/navmc . CASE            # check
    /usr/bin/python3 tests/golden/check_golden.py build/tools/navmc . CASE --update   # rewrite

The run's wall time and the file name are not part of a trace.
"""
import json
import os
import subprocess
import sys
import tempfile

# The cases: a campaign file of the repository and the navmc run options that shorten it.
CASES = {
    # The paper's case study (6-DOF flight in light turbulence, statistical EGI, radar EKF).
    "paper_case_small": ["campaigns/paper_case.toml", "--runs", "8", "--set", "scenario.duration_s=20"],
    # The same flight with the loosely coupled EGI filter on satellite GNSS and the radar's
    # unscented filter: both navigators' layouts, the GNSS receiver and the UKF.
    "paper_case_lc_ukf_small": ["campaigns/paper_case.toml", "--runs", "4", "--set", "scenario.duration_s=20",
                                "--set", "sensors.egi.mode=loosely_coupled", "--set", "sensors.egi.rate_hz=10",
                                "--set", "filters.radar.type=ukf"],
}
VOLATILE = {"file", "run_wall_mean_s"}


def summary(navmc, source_dir, case):
    args = CASES[case]
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, case + ".h5")
        subprocess.run([navmc, "run", os.path.join(source_dir, args[0]), *args[1:], "-o", out, "-q", "-j", "2"],
                       check=True)
        text = subprocess.run([navmc, "summarize", out, "--json"], check=True, capture_output=True, text=True).stdout
    s = json.loads(text)
    for k in VOLATILE:
        s.pop(k, None)
    return s


def differences(expected, actual, path=""):
    """Every leaf that differs, as 'path: expected -> actual'."""
    if isinstance(expected, dict) and isinstance(actual, dict):
        out = []
        for k in sorted(set(expected) | set(actual)):
            p = f"{path}.{k}" if path else k
            if k not in expected:
                out.append(f"{p}: (absent) -> {actual[k]!r}")
            elif k not in actual:
                out.append(f"{p}: {expected[k]!r} -> (absent)")
            else:
                out += differences(expected[k], actual[k], p)
        return out
    if isinstance(expected, list) and isinstance(actual, list) and len(expected) == len(actual):
        out = []
        for i, (e, a) in enumerate(zip(expected, actual)):
            out += differences(e, a, f"{path}[{i}]")
        return out
    return [] if expected == actual else [f"{path}: {expected!r} -> {actual!r}"]


def main():
    if len(sys.argv) < 4 or sys.argv[3] not in CASES:
        sys.exit(f"usage: {sys.argv[0]} NAVMC SOURCE_DIR CASE [--update]; cases: {', '.join(CASES)}")
    navmc, source_dir, case = sys.argv[1:4]
    golden = os.path.join(source_dir, "tests", "golden", case + ".json")
    actual = summary(navmc, source_dir, case)
    if "--update" in sys.argv[4:]:
        with open(golden, "w") as f:
            json.dump(actual, f, indent=1, sort_keys=True)
            f.write("\n")
        print(f"wrote {golden}")
        return
    with open(golden) as f:
        expected = json.load(f)
    diff = differences(expected, actual)
    if diff:
        print(f"{case}: {len(diff)} values differ from {golden} (a deliberate change: rerun with --update and "
              f"commit the diff):")
        for line in diff[:60]:
            print("  " + line)
        sys.exit(1)
    print(f"{case}: identical to {golden}")


if __name__ == "__main__":
    main()
