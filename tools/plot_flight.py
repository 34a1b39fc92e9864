#!/usr/bin/python3
"""Plot one run's 6-DOF flight written by `navmc aircraft fly CAMPAIGN.toml -o FLY.h5`.

Figures (PNG), what a flight-test engineer looks at to see that the flight is sane:

- flight_track.png: the ground track of the centre of gravity (north and east of the start)
  with the route's waypoints, the point of each waypoint pass and the steady wind; beside it
  the lateral and vertical miss of each pass.
- flight_altitude_airspeed.png: height with the waypoints' heights at their passes; true
  airspeed (flight log) with the waypoints' airspeeds, and ground speed; angle of attack and
  sideslip.
- flight_attitude.png: roll, pitch and heading of the body axes and the body rates p, q, r.
- flight_controls.png: throttle, elevator, aileron and rudder as the autopilot held them
  (flight log), with the trim in the wind at the start and the saturated steps; the normal load
  factor.
- flight_wind.png (when the flight has wind or turbulence): the gust velocity N, E, D of the
  flight log and the vertical body gust of the truth samples, with the steady wind.

Units: m and km, m/s, deg, deg/s, g0; controls in deg, throttle as a fraction. A file that is not
a `navmc aircraft fly` output exits with status 2.

    tools/plot_flight.py results/fly.h5 [-o OUTDIR]

OUTDIR defaults to <file stem>_plots/ next to the file. Uses Debian's python3-h5py,
python3-numpy and python3-matplotlib (run with /usr/bin/python3).
"""
import argparse
import math
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

RAD2DEG = 180.0 / math.pi
WGS84_A_M = 6378137.0  # [m] semi-major axis
WGS84_E2 = 6.69437999014e-3  # [1] first eccentricity squared
CONTENT = "one run's truth of a 6-DOF campaign (navmc aircraft fly)"
REQUIRED = ("body/t_s", "body/lat", "body/lon", "body/h", "body/v_eb_n", "body/euler", "body/omega_nb_b",
            "flight/log/t_s", "flight/log/airspeed", "flight/log/throttle", "flight/log/elevator",
            "flight/log/aileron", "flight/log/rudder", "flight/log/alpha", "flight/log/beta",
            "flight/log/load_factor")


def text_attr(value):
    return value.decode() if isinstance(value, bytes) else str(value)


def local_ne(lat, lon, lat0, lon0):
    """North and east of (lat0, lon0) [m] on the ellipsoid's local radii (a few tens of km: < 0.1 % off)."""
    s = math.sin(lat0)
    r_n = WGS84_A_M / math.sqrt(1.0 - WGS84_E2 * s * s)  # prime vertical
    r_m = r_n * (1.0 - WGS84_E2) / (1.0 - WGS84_E2 * s * s)  # meridian
    return (lat - lat0) * r_m, (lon - lon0) * r_n * math.cos(lat0)


class FlightPlotter:
    def __init__(self, f, outdir):
        self.f = f
        self.outdir = outdir
        self.written = []
        self.t = f["body/t_s"][()]
        self.lt = f["flight/log/t_s"][()]
        turb = text_attr(f.attrs.get("turbulence", "?"))
        self.wind = np.asarray(f.attrs.get("wind_steady_n_mps", np.zeros(3)), float)
        self.label = (f"{text_attr(f.attrs.get('campaign_name', '?'))}, run {int(f.attrs.get('run', 0))} "
                      f"(seed {int(f.attrs.get('seed', 0))}), {float(f.attrs.get('duration_s', self.t[-1])):g} s, "
                      f"turbulence {turb}")
        self.passes = {k: f[f"flight/passes/{k}"][()] for k in ("index", "t_s", "lateral_miss", "vertical_miss")} \
            if "flight/passes/t_s" in f else None
        self.route = {k: f[f"flight/route/{k}"][()] for k in ("lat", "lon", "h", "airspeed")} \
            if "flight/route/lat" in f else None

    def save(self, fig, name):
        path = os.path.join(self.outdir, f"flight_{name}.png")
        fig.savefig(path, dpi=120)
        plt.close(fig)
        self.written.append(path)

    def suptitle(self, fig, text):
        fig.suptitle(f"{text}\n{self.label}", fontsize=10)

    def wind_text(self):
        w = self.wind
        speed = math.hypot(w[0], w[1])
        if speed == 0.0 and w[2] == 0.0:
            return "no steady wind"
        frm = (math.degrees(math.atan2(-w[1], -w[0])) + 360.0) % 360.0  # the direction it blows from
        return f"steady wind {speed:.3g} m/s from {frm:.0f}°" + (f", {w[2]:+.2g} m/s down" if w[2] else "")

    # ---- ground track and passes -----------------------------------------------------------

    def track(self):
        lat, lon = self.f["body/lat"][()], self.f["body/lon"][()]
        lat0, lon0 = lat[0], lon[0]
        n, e = local_ne(lat, lon, lat0, lon0)
        fig, (a, b) = plt.subplots(1, 2, figsize=(11, 7), gridspec_kw=dict(width_ratios=(1.3, 1)))
        a.plot(e, n / 1000.0, color="tab:blue", lw=1.2, label="centre of gravity")
        a.plot(e[0], n[0] / 1000.0, "o", color="tab:blue", ms=6, label="start")
        if self.route is not None:
            rn, re_ = local_ne(self.route["lat"], self.route["lon"], lat0, lon0)
            a.plot(re_, rn / 1000.0, "k^", ms=7, mfc="none", label="waypoints")
            a.plot(np.r_[0.0, re_], np.r_[0.0, rn] / 1000.0, color="0.6", lw=0.8, ls=":", label="route legs")
            for i, (x, y) in enumerate(zip(re_, rn)):
                a.annotate(f"{i}", (x, y / 1000.0), xytext=(7, -3), textcoords="offset points", fontsize=8)
        if self.passes is not None and self.passes["t_s"].size:
            pn = np.interp(self.passes["t_s"], self.t, n)
            pe = np.interp(self.passes["t_s"], self.t, e)
            a.plot(pe, pn / 1000.0, "x", color="tab:red", ms=7, mew=1.5, label="passes")
        # The steady wind as an arrow (where it blows to, in screen directions), in the lower left corner.
        w = self.wind
        if math.hypot(w[0], w[1]) > 0:
            u = np.array([w[1], w[0]]) / math.hypot(w[0], w[1])
            a.annotate("", xy=(0.12 + 0.06 * u[0], 0.16 + 0.04 * u[1]), xytext=(0.12 - 0.06 * u[0], 0.16 - 0.04 * u[1]),
                       xycoords="axes fraction", arrowprops=dict(arrowstyle="->", color="tab:green", lw=1.5))
            a.text(0.12, 0.1, self.wind_text().replace("steady wind ", "wind\n"), transform=a.transAxes,
                   fontsize=8, color="tab:green", ha="center", va="top")
        a.set_xlabel("east of the start [m]")
        a.set_ylabel("north of the start [km]")
        a.set_title("Ground track (axes not to the same scale)", fontsize=9)
        a.grid(True, alpha=0.3)
        a.legend(fontsize=8, loc="upper left")
        if self.passes is not None and self.passes["t_s"].size:
            idx = self.passes["index"]
            x = np.arange(idx.size)
            b.bar(x - 0.2, self.passes["lateral_miss"], 0.4, color="tab:red", label="lateral (> 0: right of the waypoint)")
            b.bar(x + 0.2, self.passes["vertical_miss"], 0.4, color="tab:purple", label="vertical (> 0: above)")
            b.axhline(0.0, color="k", lw=0.8)
            b.set_xticks(x, [f"{int(i)}\n{t:.0f} s" for i, t in zip(idx, self.passes["t_s"])], fontsize=8)
            b.set_xlabel("waypoint, time of the pass")
            b.set_ylabel("miss [m]")
            b.legend(fontsize=8)
            b.grid(True, axis="y", alpha=0.3)
            nroute = self.route["lat"].size if self.route is not None else "?"
            b.set_title(f"Waypoint passes: {idx.size} of {nroute} passed", fontsize=9)
        else:
            b.text(0.5, 0.5, "no waypoint passed", transform=b.transAxes, ha="center", va="center")
            b.set_axis_off()
        self.suptitle(fig, "Ground track and waypoint passes")
        fig.tight_layout()
        self.save(fig, "track")

    # ---- altitude, speeds, aerodynamic angles -------------------------------------------------

    def altitude_airspeed(self):
        fig, ax = plt.subplots(3, 1, sharex=True, figsize=(9, 8.5))
        ax[0].plot(self.t, self.f["body/h"][()], color="tab:blue", lw=1.2, label="height (CG)")
        if self.route is not None and self.passes is not None and self.passes["t_s"].size:
            idx = self.passes["index"].astype(int)
            ax[0].plot(self.passes["t_s"], self.route["h"][idx], "k^", mfc="none", ms=7,
                       label="waypoint height at its pass")
        ax[0].set_ylabel("height above WGS-84 [m]")
        ax[0].legend(fontsize=8)
        v = self.f["body/v_eb_n"][()]
        ax[1].plot(self.lt, self.f["flight/log/airspeed"][()], color="tab:blue", lw=1.0, label="true airspeed")
        ax[1].plot(self.t, np.hypot(v[:, 0], v[:, 1]), color="tab:orange", lw=1.0, label="ground speed")
        if self.route is not None and self.passes is not None and self.passes["t_s"].size:
            idx = self.passes["index"].astype(int)
            ax[1].plot(self.passes["t_s"], self.route["airspeed"][idx], "k^", mfc="none", ms=7,
                       label="waypoint airspeed at its pass")
        ax[1].set_ylabel("speed [m/s]")
        ax[1].legend(fontsize=8, ncol=3)
        ax[2].plot(self.lt, self.f["flight/log/alpha"][()] * RAD2DEG, color="tab:blue", lw=1.0, label="angle of attack α")
        ax[2].plot(self.lt, self.f["flight/log/beta"][()] * RAD2DEG, color="tab:red", lw=1.0, label="sideslip β")
        ax[2].set_ylabel("[deg]")
        ax[2].legend(fontsize=8, ncol=2)
        for a in ax:
            a.grid(True, alpha=0.3)
        ax[-1].set_xlabel("time [s]")
        self.suptitle(fig, f"Height, speeds and aerodynamic angles ({self.wind_text()})")
        fig.tight_layout()
        self.save(fig, "altitude_airspeed")

    # ---- attitude, rates, load factor ---------------------------------------------------------

    def attitude(self):
        eul = self.f["body/euler"][()] * RAD2DEG
        heading = np.degrees(np.unwrap(np.radians(eul[:, 2])))
        rates = self.f["body/omega_nb_b"][()] * RAD2DEG
        fig, ax = plt.subplots(4, 1, sharex=True, figsize=(9, 10))
        ax[0].plot(self.t, eul[:, 0], color="tab:blue", lw=1.0)
        ax[0].set_ylabel("roll φ [deg]")
        ax[1].plot(self.t, eul[:, 1], color="tab:blue", lw=1.0)
        ax[1].set_ylabel("pitch θ [deg]")
        ax[2].plot(self.t, heading, color="tab:blue", lw=1.0)
        ax[2].set_ylabel("heading ψ [deg]")
        for j, (name, c) in enumerate((("p (roll)", "tab:blue"), ("q (pitch)", "tab:orange"), ("r (yaw)", "tab:green"))):
            ax[3].plot(self.t, rates[:, j], color=c, lw=0.8, label=name)
        ax[3].set_ylabel("body rates ω_nb_b [deg/s]")
        ax[3].legend(fontsize=8, ncol=3, loc="upper right")
        fl = self.f["flight"].attrs
        ax[0].set_title(f"max |bank| {fl.get('max_abs_bank_rad', np.nan) * RAD2DEG:.1f} deg", fontsize=9)
        for a in ax:
            a.grid(True, alpha=0.3)
        ax[-1].set_xlabel("time [s]")
        self.suptitle(fig, "Attitude of the body axes (Euler 3-2-1) and body rates")
        fig.tight_layout()
        self.save(fig, "attitude")

    # ---- controls -----------------------------------------------------------------------------

    def controls(self):
        fl = self.f["flight"].attrs
        tr = self.f["flight/trim"].attrs if "flight/trim" in self.f else {}
        fig, ax = plt.subplots(5, 1, sharex=True, figsize=(9, 11))
        rows = (("throttle", 1.0, "throttle [-]", "throttle"), ("elevator", RAD2DEG, "elevator [deg]", "elevator_rad"),
                ("aileron", RAD2DEG, "aileron [deg]", "aileron_rad"), ("rudder", RAD2DEG, "rudder [deg]", "rudder_rad"))
        for a, (name, scale, ylabel, trim_key) in zip(ax, rows):
            a.plot(self.lt, self.f[f"flight/log/{name}"][()] * scale, color="tab:blue", lw=0.9, label="flight log")
            if trim_key in tr:
                a.axhline(float(tr[trim_key]) * scale, color="k", lw=0.8, ls="--", label="trim in the wind")
            a.set_ylabel(ylabel)
        ax[0].legend(fontsize=8, ncol=2, loc="upper right")
        ax[4].plot(self.lt, self.f["flight/log/load_factor"][()], color="tab:blue", lw=0.9)
        ax[4].axhline(1.0, color="k", lw=0.8, ls=":")
        ax[4].set_ylabel("load factor n_z [g]")
        for a in ax:
            a.grid(True, alpha=0.3)
        ax[-1].set_xlabel("time [s]")
        sat = int(fl.get("saturated_steps", -1))
        self.suptitle(fig, f"Controls held by the autopilot and the normal load factor "
                           f"(saturated at {sat} of {self.lt.size} dynamics steps)")
        fig.tight_layout()
        self.save(fig, "controls")

    # ---- wind and gusts -----------------------------------------------------------------------

    def wind_figure(self):
        gust = self.f["flight/log/gust_n"][()] if "flight/log/gust_n" in self.f else None
        wg = self.f["body/w_gust"][()] if "body/w_gust" in self.f else None
        calm = (gust is None or not np.any(gust)) and (wg is None or not np.any(wg)) and not np.any(self.wind)
        if calm:
            print("note: no wind and no turbulence in this flight: flight_wind.png skipped")
            return
        fig, ax = plt.subplots(2, 1, sharex=True, figsize=(9, 6.5))
        if gust is not None:
            for j, (name, c) in enumerate((("N", "tab:blue"), ("E", "tab:orange"), ("D", "tab:green"))):
                ax[0].plot(self.lt, gust[:, j], color=c, lw=0.8, label=f"gust {name}")
            ax[0].legend(fontsize=8, ncol=3, loc="upper right")
        ax[0].set_ylabel("gust velocity, NED [m/s]")
        if wg is not None:
            ax[1].plot(self.t, wg, color="tab:purple", lw=0.6)
        ax[1].set_ylabel("vertical body gust [m/s]")
        for a in ax:
            a.grid(True, alpha=0.3)
        ax[-1].set_xlabel("time [s]")
        self.suptitle(fig, f"Turbulence (Dryden) over the {self.wind_text()}")
        fig.tight_layout()
        self.save(fig, "wind")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("flight", help="HDF5 file from `navmc aircraft fly ... -o FILE`")
    ap.add_argument("-o", "--outdir", help="output folder (default: <stem>_plots/ next to the file)")
    args = ap.parse_args()
    outdir = args.outdir or os.path.join(os.path.dirname(os.path.abspath(args.flight)),
                                         os.path.splitext(os.path.basename(args.flight))[0] + "_plots")
    try:
        f = h5py.File(args.flight, "r")
    except OSError as e:
        print(f"{args.flight}: cannot open as HDF5: {e}", file=sys.stderr)
        return 2
    with f:
        content = text_attr(f.attrs.get("content", ""))
        if content != CONTENT:
            hint = " (a campaign results file: plot it with tools/plot_campaign.py)" \
                if text_attr(f.attrs.get("format", "")) == "navmc-results 1" else ""
            print(f"{args.flight}: not a `navmc aircraft fly` output (content {content!r}){hint}", file=sys.stderr)
            return 2
        missing = [p for p in REQUIRED if p not in f]
        if missing:
            print(f"{args.flight}: incomplete `navmc aircraft fly` output: missing {', '.join(missing)}", file=sys.stderr)
            return 2
        os.makedirs(outdir, exist_ok=True)
        p = FlightPlotter(f, outdir)
        p.track()
        p.altitude_airspeed()
        p.attitude()
        p.controls()
        p.wind_figure()
    print(f"wrote {len(p.written)} PNG(s) to {outdir}:")
    for path in p.written:
        print(f"  {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
