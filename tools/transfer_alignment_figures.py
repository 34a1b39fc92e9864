#!/usr/bin/python3
# The transfer-alignment figures of issue 18 from results/ta_<route>.h5, each written by
#     navmc run campaigns/transfer_alignment.toml --set scenario.route=<route> -o results/ta_<route>.h5
# per route: the heading convergence by error (tactical grades: percentiles; all runs: count), the median
# heading σ at 120 s per grade, the smallest σ/σ0 at 300 s, and the block ANEES over t ≥ 60 s (/stats).
import h5py, numpy as np
for r in ["alignment_straight", "alignment_wing_rock", "alignment_s_turns"]:
    f = h5py.File(f"results/ta_{r}.h5", "r")
    g = f["runs/params/sensors.radar_imu.grade"][:]
    te = f["runs/radar/convergence/att/by_error_s"][:][:, 2]
    s = f["runs/radar/attitude_at/sigma"][:]
    tac = g != b"industrial_mems"
    fe = np.isfinite(te[tac])
    pct = np.round(np.percentile(te[tac][fe], [10, 50, 90]), 1) if fe.any() else "never"
    an = " ".join(f"{b} {f[f'stats/radar/anees_block/{b}/average'][:][59:].mean():.2f}" for b in ["pos", "vel", "att", "b_a", "b_g", "s_a", "s_g"])
    sig = {gg.decode(): np.round(1e3 * np.median(s[g == gg][:, 3, 2]), 2) for gg in np.unique(g)}
    print(f"{r}: tactical heading by error {fe.sum()}/{tac.sum()} p10/50/90 {pct}; all by error {np.isfinite(te).sum()}/600;"
          f" heading sigma median @120 s mrad {sig}; min sigma/sigma0 @300 s {(s[:, 4, 2] / np.radians(5)).min():.2f}; ANEES t>=60 s: {an}")
