"""Bad input and misuse, as an attacker would try them (issue 17): each case is refused before
any work starts, with exit 2 and a message naming the file, line and key (or the option), and
leaves no output behind; and no command reports a result it did not compute.

usage: hardening_test.py NAVMC SOURCE_DIR CASE      (CASE: one of the functions named case_*)
Each CASE is its own ctest test (tests/cli/CMakeLists.txt). Runs are short (a few runs of a
shortened paper case).
"""

import os
import re
import resource
import shutil
import struct
import subprocess
import sys
import tempfile
import time

import h5py
import numpy as np

NAVMC, SRC, CASE = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2]), sys.argv[3]
PAPER = os.path.join(SRC, "campaigns", "paper_case.toml")
NAV = os.path.join(SRC, "data", "gnss", "brdc1820.10n")
SP3 = os.path.join(SRC, "data", "gnss", "igs15904.sp3")
SHORT = ["--set", "scenario.duration_s=10"]


def navmc(*args, cwd=None, limit_as=None, timeout=120, env=None):
    """Runs navmc (with ENV added to the environment); returns (exit code, stdout, stderr, seconds)."""
    pre = None
    if limit_as:
        def pre():
            resource.setrlimit(resource.RLIMIT_AS, (limit_as, limit_as))
    t0 = time.monotonic()
    p = subprocess.run([NAVMC, *args], cwd=cwd, capture_output=True, text=True, timeout=timeout, preexec_fn=pre,
                       env=None if env is None else {**os.environ, **env})
    return p.returncode, p.stdout, p.stderr, time.monotonic() - t0


def expect_refused(args, *needles, cwd=None, limit_as=None, within_s=None, env=None):
    """navmc ARGS exits 2 and its stderr holds every needle (regular expressions)."""
    rc, out, err, dt = navmc(*args, cwd=cwd, limit_as=limit_as, env=env)
    print(f"$ navmc {' '.join(args)}\n  exit {rc} in {dt:.2f} s: {err.strip()[:400]}")
    assert rc == 2, f"exit {rc}, expected 2"
    for n in needles:
        assert re.search(n, err), f"stderr lacks {n!r}"
    assert "HDF5-DIAG" not in err and "bad_alloc" not in err and "infinite loop" not in err, "untranslated error"
    if within_s is not None:
        assert dt < within_s, f"took {dt:.1f} s to refuse (more than {within_s} s)"
    return err


def write(path, text):
    with open(path, "w") as f:
        f.write(text)
    return path


def campaign_with(work, replace):
    """paper_case.toml with lines replaced ({regex: new line}), written to WORK/c.toml."""
    text = open(PAPER).read()
    for pattern, line in replace.items():
        text, n = re.subn(pattern, line, text, flags=re.M)
        assert n == 1, pattern
    return write(os.path.join(work, "c.toml"), text)


def line_of(path, needle):
    for i, line in enumerate(open(path), 1):
        if needle in line:
            return i
    raise AssertionError(needle)


def small_results(work, name="f.h5", runs=4):
    out = os.path.join(work, name)
    rc, _, err, _ = navmc("run", PAPER, "--runs", str(runs), "-q", "-o", out, *SHORT)
    assert rc == 0, err
    return out


# ---- size and range contracts ----------------------------------------------------------------

def case_constellation_not_a_file(work):
    """/dev/zero, a FIFO, a folder and a 300 MiB file as the constellation: refused at once."""
    fifo = os.path.join(work, "fifo")
    os.mkfifo(fifo)
    huge = os.path.join(work, "huge.rnx")
    with open(huge, "wb") as f:
        f.truncate(300 << 20)  # sparse: no disk used
    for name, why in (("/dev/zero", "not a regular file"), (fifo, "not a regular file"), (work, "is a folder"),
                      (huge, r"is 300 MiB, larger than the 256 MiB")):
        expect_refused(["validate", PAPER, "--set", f'sensors.gnss.constellation="{name}"'],
                       r"--set\[0\]:1:\d+: sensors\.gnss\.constellation: ", why, within_s=5)
    c = campaign_with(work, {r"^\[sensors\.egi\]$": '[sensors.gnss]\nconstellation = "/dev/zero"\n\n[sensors.egi]'})
    line = line_of(c, 'constellation = "/dev/zero"')
    expect_refused(["run", c, "--runs", "2", "-o", os.path.join(work, "out.h5")],
                   re.escape(c) + f":{line}:\\d+: sensors.gnss.constellation", within_s=5)
    assert not os.path.exists(os.path.join(work, "out.h5")) and not os.path.exists(os.path.join(work, "out.h5.segments"))


def case_campaign_file_not_a_file(work):
    """The campaign file itself: /dev/zero or a 10 MiB file."""
    expect_refused(["validate", "/dev/zero"], "/dev/zero: .*not a regular file", within_s=5)
    big = os.path.join(work, "big.toml")
    with open(big, "w") as f:
        f.write("# " + "x" * (10 << 20) + "\n")
    expect_refused(["validate", big], re.escape(big) + r": is 10 MiB, larger than the 4 MiB", within_s=5)


def case_duration_too_long(work):
    """duration_s = 1e9: refused by validate and by run before any work (no output)."""
    c = campaign_with(work, {r"^duration_s = 100\.0 .*$": "duration_s = 1e9"})
    line = line_of(c, "duration_s = 1e9")
    key = re.escape(c) + f":{line}:\\d+: scenario.duration_s: "
    expect_refused(["validate", c], key, r"100000000001 truth samples", r"limits\.samples_per_run", within_s=10)
    out = os.path.join(work, "out.h5")
    expect_refused(["run", c, "--runs", "2", "-o", out], key, within_s=10)
    assert not os.path.exists(out) and not os.path.exists(out + ".segments"), "a refused run left output"


def case_duration_memory(work):
    """A flight that fits the time limit but not the memory limit: the figures and the key to raise."""
    args = ["--set", "scenario.duration_s=1e6", "--set", "limits.samples_per_run=1e9", "--set", "limits.memory_gib=16"]
    expect_refused(["validate", PAPER, *args], r"scenario.duration_s: the campaign implies about [0-9.]+ GiB of memory",
                   r"more than the limit of 16 GiB \(limits.memory_gib\)", r"raise limits.memory_gib", within_s=10)
    rc, out, err, _ = navmc("validate", PAPER, *args[:4], "--set", "limits.memory_gib=1000")
    assert rc == 0, err
    assert re.search(r"memory_gib = 1000 +# limit 1000 GiB; this campaign: about", out), out
    # A Latin hypercube's permutations (4 bytes per run and dimension; found by the campaign
    # fuzzer: runs = 2^32 ended in bad_alloc).
    lhs = os.path.join(SRC, "campaigns", "overnight.toml")
    expect_refused(["validate", lhs, "--set", "campaign.runs=4294967296", "--set", "limits.memory_gib=8"],
                   r"campaign.runs: Latin hypercube sampling of 4294967296 runs in \d+ dimensions holds [0-9.]+ GiB",
                   limit_as=4 << 30, within_s=20)
    # The threads of a run count: 40 runs in flight need more than one.
    one = ["--set", "scenario.duration_s=20000", "--set", "limits.memory_gib=8"]
    rc, _, err, _ = navmc("validate", PAPER, *one)
    assert rc == 0, err
    expect_refused(["run", PAPER, *one, "-j", "40", "--runs", "40", "-o", os.path.join(work, "o.h5")],
                   r"-j = 40: the campaign implies about .* × 40 threads", r"run fewer threads \(-j\)", within_s=10)
    assert not os.listdir(work), os.listdir(work)


def case_runs_one_range(work):
    """campaign.runs and --runs share one range, [1, 2^40]."""
    c = campaign_with(work, {r"^runs = 1000 .*$": "runs = 9223372036854775807"})
    rule = r"campaign.runs: must be in \[1, 1099511627776\]"
    expect_refused(["validate", c], re.escape(c) + f":{line_of(c, 'runs = 9223')}:\\d+: " + rule)
    expect_refused(["validate", PAPER, "--set", "campaign.runs=1099511627777"], r"--set\[0\]:1:\d+: " + rule)
    expect_refused(["run", PAPER, "--runs", "1099511627777"], r"--runs: Value 1099511627777 not in range 1 to 1099511627776")


def case_name_leaves_results(work):
    """A name that would put the default output outside results/ is refused."""
    for name, why in (("../../x", "must not start with '.'"), ("a/b", "must not contain '/'"), ("", "must not be empty"),
                      ("tab\tname", "control characters")):
        expect_refused(["validate", PAPER, "--set", f'campaign.name="{name}"'], r"campaign.name: .*" + re.escape(why))
    expect_refused(["run", PAPER, "--runs", "1", "--set", 'campaign.name="../../escaped"'], "campaign.name", cwd=work)
    assert not os.path.exists(os.path.join(work, "..", "..", "escaped.h5")) and not os.listdir(work)


def case_sp3_epoch_count(work):
    """An SP3 header claiming 9,999,999 epochs, under a 1 GiB address-space limit: refused with
    its file and line (the count is checked against the file, never used to reserve memory)."""
    lines = open(SP3).read().splitlines(True)
    lines[0] = lines[0][:32] + "9999999" + lines[0][39:]
    bad = write(os.path.join(work, "bad.sp3"), "".join(lines))
    last = len(lines)
    expect_refused(["gnss", "orbit-check", "--nav", NAV, "--sp3", bad],
                   re.escape(bad) + f":{last}: truncated: header states 9999999 epochs, found 96",
                   limit_as=1 << 30, within_s=20)
    c = campaign_with(work, {r"^\[sensors\.egi\]$": f'[sensors.gnss]\nconstellation = "{bad}"\n\n[sensors.egi]'})
    expect_refused(["validate", c], "sensors.gnss.constellation: .*bad.sp3:" + str(last) + ": truncated",
                   limit_as=1 << 30, within_s=20)


def case_options_nan_negative(work):
    """--checkpoint-seconds nan, --run -1 and other numbers CLI11 would take."""
    expect_refused(["run", PAPER, "--checkpoint-seconds", "nan", "-o", os.path.join(work, "o.h5")],
                   r"--checkpoint-seconds: must be a finite number \(got nan\)")
    expect_refused(["run", PAPER, "--checkpoint-runs", "-1"], r"--checkpoint-runs: Value -1 not in range 1 to")
    expect_refused(["gnss", "sky", "--builtin", "--lat-deg", "0", "--lon-deg", "0", "--alt-m", "inf", "--time",
                    "2020-06-25T12:00:00Z"], r"--alt-m: must be a finite number \(got inf\)")
    expect_refused(["gnss", "sky", "--builtin", "--lat-deg", "nan", "--lon-deg", "0", "--alt-m", "0", "--time",
                    "2020-06-25T12:00:00Z"], r"--lat-deg: must be a finite number")
    # Rates by the memory they imply (both used to end in std::bad_alloc).
    expect_refused(["imu", "allan", "--grade", "navigation", "--hours", "0.01", "--rate", "1e9"],
                   r"--rate = 1000000000: gives more than 10\^8 samples", within_s=5)
    expect_refused(["demo", "--rate-hz", "1e9"], r"--rate-hz = 1000000000: gives more than 10\^7 samples", within_s=5)
    f = small_results(work, runs=2)
    expect_refused(["rerun", f, "--run", "-1"], r"--run: must not be negative \(got -1\)")
    assert sorted(os.listdir(work)) == ["f.h5"], os.listdir(work)


# ---- no output that lies ---------------------------------------------------------------------

def case_orbit_check_nothing_to_compare(work):
    """orbit-check with no comparable pair (a header-only nav file, another day's SP3) exits 2."""
    rc, out, err, _ = navmc("gnss", "orbit-check", "--nav", NAV, "--sp3", SP3)
    assert rc == 0 and re.search(r"over [1-9][0-9]* \(epoch, satellite\) pairs", out), err
    text = open(NAV).read()
    header = write(os.path.join(work, "header.10n"), text[: text.index("END OF HEADER") + len("END OF HEADER\n")])
    expect_refused(["gnss", "orbit-check", "--nav", header, "--sp3", SP3],
                   re.escape(header) + r": no \(epoch, satellite\) pair to compare")
    # The same SP3 a week later: no broadcast record covers any epoch.
    lines = open(SP3).read().splitlines(True)
    shifted = [l.replace("2010  7  1", "2010  7  8") if l.startswith(("#", "*")) else l for l in lines]
    shifted[1] = shifted[1][:3] + "1591" + shifted[1][7:]  # the GPS week on line 2
    later = write(os.path.join(work, "later.sp3"), "".join(shifted))
    expect_refused(["gnss", "orbit-check", "--nav", NAV, "--sp3", later, "--json"], r"no \(epoch, satellite\) pair")


def case_output_over_input(work):
    """An output never replaces an input of the same command (another spelling, a symlink)."""
    f = small_results(work)
    before = open(f, "rb").read()
    link = os.path.join(work, "link.h5")
    os.symlink(f, link)
    for args in (["rerun", f, "--run", "2", "-o", f, "--overwrite"],
                 ["rerun", link, "--run", "2", "-o", os.path.join(work, ".", "f.h5"), "--overwrite"],
                 ["export", f, "--csv", "-o", f, "--overwrite"],
                 ["merge", f, f, "--overwrite"]):
        expect_refused(args, r"(is the input|is one of the inputs)")
    c = shutil.copy(PAPER, os.path.join(work, "c.toml"))
    expect_refused(["run", c, "--runs", "2", "-o", c, "--overwrite"], r"-o = .*c.toml: is the input")
    expect_refused(["aircraft", "fly", c, "-o", c, "--overwrite"], r"-o = .*c.toml: is the input")
    assert open(f, "rb").read() == before, "the input changed"
    assert open(c).read() == open(PAPER).read()


def damage(src, dst, edit):
    shutil.copy(src, dst)
    with h5py.File(dst, "r+") as h:
        edit(h)
    return dst


def case_dataset_lengths_disagree(work):
    """A results file where one /runs dataset has fewer rows is refused by every reader,
    naming the dataset (summarize used to print "24 of 24 runs" and a median of the rows it had)."""
    f = small_results(work, runs=6)

    def shorten(path, rows):
        def edit(h):
            data = h[path][:rows]
            del h[path]
            h[path] = data
        return edit

    bad = damage(f, os.path.join(work, "bad.h5"), shorten("runs/radar/nees_mean", 2))
    want = r"bad.h5: /runs/radar/nees_mean has 2 rows, /runs/index has 6: the file is damaged"
    for args in (["summarize", bad], ["summarize", bad, "--json"], ["export", bad, "--csv"], ["sensitivity", bad],
                 ["compare", f, bad], ["rerun", bad, "--run", "1", "-o", os.path.join(work, "r.h5")],
                 ["merge", os.path.join(work, "m.h5"), bad], ["status", bad]):
        expect_refused(args, want)
    stats = damage(f, os.path.join(work, "stats.h5"), shorten("stats/radar/rms/pos", 7))
    expect_refused(["summarize", stats], r"/stats/radar/rms/pos has 7 epochs, /stats/radar/t_s has 10")
    # a χ² bound shorter than its average (found by the results fuzzer: engine::summarize_results,
    # called without the layout check, read past its end; it now checks too)
    bound = damage(f, os.path.join(work, "bound.h5"), shorten("stats/radar/anees/hi", 3))
    expect_refused(["summarize", bound], r"bound.h5: /stats/radar/anees/hi has 3 epochs")
    # a /runs column claiming billions of values per run (the results fuzzer: bad_alloc)
    def wide(h):
        del h["runs/radar/nees_mean"]
        h.create_dataset("runs/radar/nees_mean", shape=(6, 1 << 20, 1 << 12), dtype="f8")
    huge = damage(f, os.path.join(work, "wide.h5"), wide)
    expect_refused(["export", huge, "--csv"], r"wide.h5: /runs/radar/nees_mean: more than 4096 values per run")

    def series(h):
        data = h["timeseries/radar/nees"][:, :5]
        del h["timeseries/radar/nees"]
        h["timeseries/radar/nees"] = data
    ts = damage(f, os.path.join(work, "ts.h5"), series)
    expect_refused(["export", ts, "--csv"], r"/timeseries/radar/nees is not \(6 runs × 10 epochs\)")
    assert sorted(os.listdir(work)) == ["bad.h5", "bound.h5", "f.h5", "stats.h5", "ts.h5", "wide.h5"], os.listdir(work)


def case_failed_rerun_leaves_nothing(work):
    """A rerun that fails (here: the disk fills, ulimit -f) leaves no output, not a file that
    looks complete; one that succeeds leaves a whole file."""
    f = small_results(work)
    out = os.path.join(work, "r.h5")
    p = subprocess.run(["bash", "-c", f'ulimit -f 200; exec "{NAVMC}" rerun "{f}" --run 1 -o "{out}" -q'],
                       capture_output=True, text=True)
    print(p.returncode, p.stderr.strip())
    assert p.returncode == 1 and "File too large" in p.stderr and "errno" not in p.stderr, p.stderr
    assert sorted(os.listdir(work)) == ["f.h5"], os.listdir(work)
    rc, out_text, err, _ = navmc("rerun", f, "--run", "1", "-o", out)
    assert rc == 0 and "bit-identical" in out_text, err
    with h5py.File(out, "r") as h:
        assert h.attrs["status"] == "rerun" and h.attrs["runs_committed"] == 1, dict(h.attrs)


def case_hdf5_errors_translated(work):
    """Damaged HDF5 input: exit 2, a message a user can act on, no HDF5 internals."""
    f = small_results(work)
    trunc = os.path.join(work, "trunc.h5")
    with open(f, "rb") as a, open(trunc, "wb") as b:
        b.write(a.read(20000))
    err = expect_refused(["summarize", trunc], r"trunc.h5: .*the file is truncated \(20000 of its \d+ bytes\)")
    assert "sblock" not in err and "eof =" not in err
    typ = damage(f, os.path.join(work, "typ.h5"), lambda h: h.attrs.__setitem__("runs_committed", "x"))
    expect_refused(["summarize", typ], r"typ.h5: /: cannot read attribute 'runs_committed'")
    junk = write(os.path.join(work, "junk.h5"), "\x89HDF\r\n\x1a\n" + "x" * 5000)
    expect_refused(["export", junk, "--csv"], r"junk.h5")
    rc, _, err, _ = navmc("aircraft", "fly", PAPER, "-o", "/proc/no/such/x.h5")
    assert rc == 1 and "No such file or directory" in err and "errno" not in err and "o_flags" not in err, err


def case_link_cycle(work):
    """A group hard-linked into itself (found by the results fuzzer): every reader used to
    recurse until memory ran out; now refused at once, naming the link."""
    f = small_results(work)
    loop = damage(f, os.path.join(work, "loop.h5"), lambda h: h["stats/radar/rms"].__setitem__("again", h["stats/radar"]))
    for args in (["summarize", loop], ["export", loop, "--csv"], ["status", loop]):
        expect_refused(args, r"loop.h5: /stats/radar/rms/again: cannot open member: the group is linked into itself",
                       limit_as=2 << 30, within_s=20)


def case_library_crash_and_loop(work):
    """A byte changed where HDF5 keeps no checksum, or where a failed one leads libhdf5 1.10.8
    into its own bug (the results fuzzer's crash under H5Literate and loop under H5Aread): the
    reader used to die on SIGSEGV or spin forever; every reader now refuses the file, from the
    probe process that reads it first, naming the object, with exit 2."""
    f = small_results(work)
    data = open(f, "rb").read()
    # a v2 B-tree leaf of a group's link names (dense storage): its first record's heap ID
    leaf = data.find(b"BTLF\x00\x05")
    assert leaf > 0, "no dense link storage in the file"
    crash = bytearray(data)
    crash[leaf + 20] = 0x10 if crash[leaf + 20] != 0x10 else 0x11
    crash_h5 = os.path.join(work, "crash.h5")
    open(crash_h5, "wb").write(crash)
    for args in (["summarize", crash_h5], ["export", crash_h5, "--csv"], ["status", crash_h5],
                 ["rerun", crash_h5, "--run", "1", "-o", os.path.join(work, "r.h5")]):
        expect_refused(args, r"crash.h5: /\S.*: cannot open file read-only: the file is damaged: reading this object "
                             r"crashed the HDF5 library \((SIG[A-Z]+|exit status \d+)\)", within_s=20)
    assert not os.path.exists(os.path.join(work, "r.h5"))
    # the global heap of the string attributes: its second object made a free-space entry of
    # size 0 (heap index and size zeroed), which libhdf5 1.10.8 steps over by 0 bytes, forever
    heap = data.find(b"GCOL")
    assert heap > 0, "no global heap in the file"
    first_size = struct.unpack("<Q", data[heap + 24:heap + 32])[0]
    second = heap + 16 + 16 + (first_size + 7) // 8 * 8
    loop = bytearray(data)
    loop[second:second + 2] = b"\0\0"
    loop[second + 8:second + 16] = b"\0" * 8
    loop_h5 = os.path.join(work, "loop.h5")
    open(loop_h5, "wb").write(loop)
    for args in (["summarize", loop_h5], ["status", loop_h5]):
        expect_refused(args, r"loop.h5: /.*: cannot open file read-only: the file is damaged: reading this object made "
                             r"no progress for 1 s", r"NAVMC_HDF5_PROBE_STALL_S", env={"NAVMC_HDF5_PROBE_STALL_S": "1"},
                       within_s=15)
    rc, _, err, _ = navmc("summarize", f, env={"NAVMC_HDF5_PROBE_STALL_S": "soon"})
    assert rc == 2 and "NAVMC_HDF5_PROBE_STALL_S = 'soon'" in err, (rc, err)


def case_recorded_folder_unreadable(work):
    """A results file whose recorded campaign folder the OS cannot look up (a name of 5000
    bytes; found by the results fuzzer): rerun used to end in an uncaught filesystem_error;
    the folder is taken as gone and the campaign is read as recorded."""
    f = small_results(work)
    odd = damage(f, os.path.join(work, "odd.h5"), lambda h: h.attrs.__setitem__("campaign_dir", "/" + "x" * 5000))
    rc, out_text, err, _ = navmc("rerun", odd, "--run", "1", "-o", os.path.join(work, "r.h5"))
    assert rc == 0 and "bit-identical" in out_text and "filesystem" not in err, (rc, err[:300])


def main():
    fn = globals().get("case_" + CASE)
    if fn is None:
        sys.exit(f"unknown case {CASE!r}")
    work = tempfile.mkdtemp(prefix="navmc_hardening_")
    try:
        fn(work)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(f"{CASE}: ok")


if __name__ == "__main__":
    main()
