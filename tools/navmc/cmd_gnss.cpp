// navmc gnss orbit-check | navmc gnss sky: broadcast minus precise orbits over a day, and the
// satellites in view from a point at an instant.

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "core/error.hpp"
#include "engine/campaign.hpp"
#include "gnss/broadcast.hpp"
#include "gnss/builtin_constellation.hpp"
#include "gnss/orbit_check.hpp"
#include "gnss/rinex_nav.hpp"
#include "gnss/sky.hpp"
#include "gnss/sp3.hpp"
#include "core/text_file.hpp"
#include "core/units.hpp"

namespace navmc::cli {
namespace {

/// The whole file; DataFileError (exit 2) if it cannot be read.
std::string read_file(const std::string& path) {
  return read_text_file(path, path, kMaxOrbitFileBytes, "a RINEX navigation or SP3 file");
}

// ---- orbit-check ------------------------------------------------------------------------------

struct OrbitCheckOptions {
  std::string nav, sp3;
  bool json = false;
};

int run_orbit_check(const OrbitCheckOptions& o) {
  const gnss::BroadcastEphemerides brdc(gnss::parse_rinex_nav(read_file(o.nav), o.nav));
  const gnss::Sp3Data sp3 = gnss::parse_sp3(read_file(o.sp3), o.sp3);
  const gnss::OrbitCheck r = gnss::check_broadcast_against_sp3(brdc, sp3);
  if (r.n == 0) {  // nothing compared: no RMS to report (an RMS of 0 m would be a lie)
    std::string why = "no (epoch, satellite) pair to compare with " + o.sp3 + " (" + std::to_string(sp3.epochs.size()) +
                      " epochs from " + gnss::format_gpst(sp3.epochs.front()) + "): the broadcast file holds " +
                      brdc.describe();
    if (!r.excluded.empty()) {
      const std::string& reason = r.excluded.front().reason;
      why += "; " + std::to_string(r.excluded.size()) + " satellite(s) left out, e.g. " + r.excluded.front().sat + ": " +
             reason.substr(0, reason.find("; "));
    }
    throw DataFileError(o.nav, 0, why);
  }
  if (o.json) {
    std::string out = "{\"nav\": " + json_string(o.nav) + ", \"sp3\": " + json_string(o.sp3) +
                      ", \"n\": " + std::to_string(r.n) + ", \"rms_3d_m\": " + json_number(r.rms_3d_m) +
                      ", \"max_3d_m\": " + json_number(r.max_3d_m) + ", \"p95_3d_m\": " + json_number(r.p95_3d_m) +
                      ", \"rms_radial_m\": " + json_number(r.rms_radial_m) + ", \"rms_along_m\": " +
                      json_number(r.rms_along_m) + ", \"rms_cross_m\": " + json_number(r.rms_cross_m) +
                      ", \"mean_radial_m\": " + json_number(r.mean_radial_m) + ", \"excluded\": [";
    for (std::size_t i = 0; i < r.excluded.size(); ++i) {
      out += (i ? ", " : "") + std::string("{\"sat\": ") + json_string(r.excluded[i].sat) +
             ", \"reason\": " + json_string(r.excluded[i].reason) + "}";
    }
    out += "], \"per_satellite\": [";
    for (std::size_t i = 0; i < r.per_satellite.size(); ++i) {
      const gnss::SatelliteOrbitCheck& s = r.per_satellite[i];
      out += (i ? ", " : "") + std::string("{\"sat\": ") + json_string(gnss::gps_sat_id(s.prn)) + ", \"n\": " +
             std::to_string(s.n) + ", \"rms_3d_m\": " + json_number(s.rms_3d_m) + ", \"max_3d_m\": " +
             json_number(s.max_3d_m) + ", \"mean_radial_m\": " + json_number(s.mean_radial_m) + "}";
    }
    std::printf("%s]}\n", out.c_str());
    return 0;
  }
  std::printf("broadcast %s\n  %s\nprecise   %s (SP3-%c, %s, %zu epochs of %g s)\n\n", o.nav.c_str(),
              brdc.describe().c_str(), o.sp3.c_str(), sp3.version, sp3.coordinate_system.c_str(), sp3.epochs.size(),
              sp3.interval_s);
  std::printf("broadcast - precise over %d (epoch, satellite) pairs\n", r.n);
  std::printf("  RMS 3-D %.3f m   95 %% %.3f m   max %.3f m\n", r.rms_3d_m, r.p95_3d_m, r.max_3d_m);
  std::printf("  RMS radial %.3f m   along %.3f m   cross %.3f m   mean radial %+.3f m\n\n", r.rms_radial_m,
              r.rms_along_m, r.rms_cross_m, r.mean_radial_m);
  std::printf("  sat    n   RMS 3-D   max 3-D   mean radial  [m]\n");
  for (const gnss::SatelliteOrbitCheck& s : r.per_satellite) {
    std::printf("  %s %4d %9.3f %9.3f %+12.3f\n", gnss::gps_sat_id(s.prn).c_str(), s.n, s.rms_3d_m, s.max_3d_m, s.mean_radial_m);
  }
  if (!r.excluded.empty()) std::printf("\nleft out:\n");
  for (const gnss::ExcludedSatellite& x : r.excluded) std::printf("  %s: %s\n", x.sat.c_str(), x.reason.c_str());
  return 0;
}

// ---- sky --------------------------------------------------------------------------------------

struct SkyOptions {
  std::string nav;
  bool builtin = false;
  double lat_deg = 0.0, lon_deg = 0.0, alt_m = 0.0;
  std::string time;
  double mask_deg = 10.0;
  bool json = false;
};

int run_sky(const SkyOptions& o) {
  require(std::isfinite(o.lat_deg) && std::abs(o.lat_deg) <= 90.0, "--lat-deg", o.lat_deg, "must be in [-90, 90]");
  require(std::isfinite(o.lon_deg) && std::abs(o.lon_deg) <= 180.0, "--lon-deg", o.lon_deg, "must be in [-180, 180]");
  require(std::isfinite(o.alt_m) && o.alt_m > -1000.0 && o.alt_m < 1e5, "--alt-m", o.alt_m,
          "must be between -1000 m and 100 km");
  require(std::isfinite(o.mask_deg) && o.mask_deg >= 0.0 && o.mask_deg < 90.0, "--mask-deg", o.mask_deg,
          "must be in [0, 90)");
  const std::optional<std::int64_t> utc = engine::parse_epoch_utc(o.time);
  if (!utc) throw ConfigError("--time", o.time, "must be an RFC 3339 / ISO 8601 date-time with a zone, e.g. 2020-06-25T12:00:00Z");
  std::unique_ptr<gnss::SatelliteSource> source;
  if (o.builtin) {
    source = std::make_unique<gnss::BuiltinConstellation>();
  } else {
    source = std::make_unique<gnss::BroadcastEphemerides>(gnss::parse_rinex_nav(read_file(o.nav), o.nav));
  }
  const gnss::GpsTime t = gnss::gps_from_utc(*utc);
  const earth::Lla rx{o.lat_deg * units::kDeg_rad, o.lon_deg * units::kDeg_rad, o.alt_m};
  const std::vector<gnss::SkySatellite> sky = gnss::visible_satellites(*source, t, rx, o.mask_deg * units::kDeg_rad);
  std::vector<Vec3> u;
  for (const gnss::SkySatellite& s : sky) u.push_back(s.look.u_n);
  const std::optional<gnss::Dops> d = gnss::dops_from_lines_of_sight(u);
  if (o.json) {
    std::string out = "{\"source\": " + json_string(source->describe()) + ", \"time_utc\": " +
                      json_string(engine::format_epoch_utc(*utc)) + ", \"time_gpst\": " +
                      json_string(gnss::format_gpst(t)) + ", \"gps_week\": " + std::to_string(t.week()) +
                      ", \"gps_tow_s\": " + json_number(t.tow_s()) + ", \"mask_deg\": " + json_number(o.mask_deg) +
                      ", \"visible\": " + std::to_string(sky.size()) + ", \"satellites\": [";
    for (std::size_t i = 0; i < sky.size(); ++i) {
      out += (i ? ", " : "") + std::string("{\"sat\": ") + json_string(gnss::gps_sat_id(sky[i].prn)) + ", \"azimuth_deg\": " +
             json_number(sky[i].look.azimuth_rad / units::kDeg_rad) + ", \"elevation_deg\": " +
             json_number(sky[i].look.elevation_rad / units::kDeg_rad) + ", \"range_m\": " + json_number(sky[i].look.range_m) + "}";
    }
    out += "], \"dop\": ";
    out += d ? "{\"gdop\": " + json_number(d->gdop) + ", \"pdop\": " + json_number(d->pdop) + ", \"hdop\": " +
                   json_number(d->hdop) + ", \"vdop\": " + json_number(d->vdop) + ", \"tdop\": " + json_number(d->tdop) +
                   "}"
             : std::string("null");
    std::printf("%s}\n", out.c_str());
    return 0;
  }
  std::printf("%s\n%s (%s, week %d, tow %.3f s) at %.6f deg, %.6f deg, %.1f m, mask %g deg\n\n",
              source->describe().c_str(), engine::format_epoch_utc(*utc).c_str(), gnss::format_gpst(t).c_str(),
              t.week(), t.tow_s(), o.lat_deg, o.lon_deg, o.alt_m, o.mask_deg);
  std::printf("  sat  azimuth  elevation  [deg]   range [km]\n");
  for (const gnss::SkySatellite& s : sky) {
    std::printf("  %s %8.2f %10.2f %16.1f\n", gnss::gps_sat_id(s.prn).c_str(), s.look.azimuth_rad / units::kDeg_rad,
                s.look.elevation_rad / units::kDeg_rad, s.look.range_m / 1000.0);
  }
  std::printf("\n%zu visible", sky.size());
  if (d) {
    std::printf("; GDOP %.2f  PDOP %.2f  HDOP %.2f  VDOP %.2f  TDOP %.2f\n", d->gdop, d->pdop, d->hdop, d->vdop,
                d->tdop);
  } else {
    std::printf("; no DOP (fewer than 4 satellites)\n");
  }
  return 0;
}

}  // namespace

void register_gnss(CLI::App& app, std::vector<Command>& commands) {
  CLI::App* gnss = app.add_subcommand("gnss", "GNSS: orbit checks and sky views");
  gnss->require_subcommand(1);

  auto oc = std::make_shared<OrbitCheckOptions>();
  CLI::App* c = gnss->add_subcommand("orbit-check", "broadcast minus precise orbits at every SP3 epoch");
  c->add_option("--nav", oc->nav, "RINEX 2.1x / 3.0x GPS navigation file")->required();
  c->add_option("--sp3", oc->sp3, "SP3-c / SP3-d precise orbit file of the same day")->required();
  c->add_flag("--json", oc->json, "print JSON");
  commands.push_back({c, [oc] { return run_orbit_check(*oc); }});

  auto so = std::make_shared<SkyOptions>();
  CLI::App* s = gnss->add_subcommand("sky", "satellites in view, azimuth, elevation and DOPs");
  auto* nav = s->add_option("--nav", so->nav, "RINEX navigation file");
  auto* builtin = s->add_flag("--builtin", so->builtin, "the built-in constellation (no file)");
  nav->excludes(builtin);
  s->add_option("--lat-deg", so->lat_deg, "geodetic latitude [deg]")->required();
  s->add_option("--lon-deg", so->lon_deg, "longitude [deg]")->required();
  s->add_option("--alt-m", so->alt_m, "height above the WGS-84 ellipsoid [m]")->required();
  s->add_option("--time", so->time, "instant, ISO 8601 / RFC 3339 with a zone (e.g. 2020-06-25T12:00:00Z)")->required();
  s->add_option("--mask-deg", so->mask_deg, "elevation mask [deg] (default 10)");
  s->add_flag("--json", so->json, "print JSON");
  commands.push_back({s, [so, nav, builtin] {
                        if (nav->count() + builtin->count() != 1) {
                          throw ConfigError("--nav / --builtin", "(none)", "give one satellite source");
                        }
                        return run_sky(*so);
                      }});
}

}  // namespace navmc::cli
