#!/usr/bin/python3
"""navmc run --mpi: the file of an MPI job equals one process's, bit for bit, for any number
of ranks; a rank killed mid-campaign leaves its committed segments and --resume (under MPI or
on one machine) completes the campaign to the same file.

    mpi_test.py NAVMC MPIRUN CAMPAIGN.toml WORKDIR

mpirun runs with --oversubscribe (more ranks than cores) and, as root, with OpenMPI's
allow-run-as-root variables set.
"""
import glob
import os
import signal
import subprocess
import sys
import time

from h5compare import differences

RUNS = 60


def command(navmc, campaign, out, *extra):
    return [navmc, "run", campaign, "-o", out, "--runs", str(RUNS), "--set", "scenario.duration_s=20",
            "--set", "record.full_timeseries_runs=12", "--checkpoint-runs", "4", "-j", "1", "-q", *extra]


def mpi(mpirun, ranks, cmd):
    return [mpirun, "-n", str(ranks), "--oversubscribe", *cmd, "--mpi"]


def rank_pids():
    """{rank: pid} of the running navmc ranks (from their environment)."""
    out = {}
    for env in glob.glob("/proc/[0-9]*/environ"):
        pid = int(env.split("/")[2])
        try:
            with open(env, "rb") as f:
                vars_ = dict(v.split(b"=", 1) for v in f.read().split(b"\0") if b"=" in v)
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                cmd = f.read()
        except OSError:
            continue
        if b"OMPI_COMM_WORLD_RANK" in vars_ and b"--mpi" in cmd and b"mpirun" not in cmd.split(b"\0")[0]:
            out[int(vars_[b"OMPI_COMM_WORLD_RANK"])] = pid
    return out


def main():
    navmc, mpirun, campaign, work = sys.argv[1:5]
    env = dict(os.environ)
    if os.geteuid() == 0:
        env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    p = lambda name: os.path.join(work, name)  # noqa: E731
    problems = []
    subprocess.run(command(navmc, campaign, p("one.h5")), check=True)
    for ranks in (1, 2, 3):
        out = p(f"mpi{ranks}.h5")
        r = subprocess.run(mpi(mpirun, ranks, command(navmc, campaign, out)), env=env, capture_output=True, text=True)
        if r.returncode != 0:
            problems.append(f"mpirun -n {ranks}: exit {r.returncode}: {r.stderr.strip()[-600:]}")
            continue
        bad, n = differences(p("one.h5"), out)
        problems += [f"mpirun -n {ranks}: {b}" for b in bad]
        print(f"mpirun -n {ranks}: {n - len(bad)} of {n} datasets identical to one process's file")
        if os.path.isdir(out + ".segments"):
            problems.append(f"mpirun -n {ranks}: the segments folder remains")

    for victim, resume in ((1, "mpi"), (0, "one machine")):
        out = p(f"killed{victim}.h5")
        job = subprocess.Popen(mpi(mpirun, 3, command(navmc, campaign, out)), env=env,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        deadline = time.monotonic() + 60
        while job.poll() is None and time.monotonic() < deadline and len(glob.glob(out + ".segments/seg-*")) < 3:
            time.sleep(0.002)
        pids = rank_pids()
        if victim not in pids or job.poll() is not None:
            problems.append(f"could not find rank {victim} of a running job (found {pids}, job exit {job.poll()})")
            job.kill()
            job.wait()
            continue
        os.kill(pids[victim], signal.SIGKILL)
        rc = job.wait()
        committed = len(glob.glob(out + ".segments/seg-*"))
        print(f"rank {victim} killed: mpirun exit {rc}, {committed} committed segments, file exists: {os.path.exists(out)}")
        cmd = command(navmc, campaign, out, "--resume")
        r = subprocess.run(mpi(mpirun, 2, cmd) if resume == "mpi" else cmd, env=env, capture_output=True, text=True)
        if r.returncode != 0:
            problems.append(f"--resume ({resume}) after rank {victim} was killed: exit {r.returncode}: {r.stderr[-400:]}")
            continue
        bad, n = differences(p("one.h5"), out)
        problems += [f"rank {victim} killed, resumed ({resume}): {b}" for b in bad]
        print(f"rank {victim} killed, --resume ({resume}): {n - len(bad)} of {n} datasets identical")
    if problems:
        print(f"{len(problems)} PROBLEM(S):\n  " + "\n  ".join(problems[:20]))
        return 1
    print("MPI jobs of 1, 2 and 3 ranks, and a killed rank resumed, equal one process's file")
    return 0


if __name__ == "__main__":
    sys.exit(main())
