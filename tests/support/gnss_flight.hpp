#pragma once
// What the GNSS tests share: the built-in constellation as a satellite source, and a receiver
// flying north-east at 200 m/s, 3 km up over Seoul.

#include <memory>

#include "core/types.hpp"
#include "core/units.hpp"
#include "earth/earth.hpp"
#include "gnss/builtin_constellation.hpp"

namespace navmc::test {

inline std::shared_ptr<const gnss::SatelliteSource> builtin_source() {
  static const std::shared_ptr<const gnss::SatelliteSource> s = std::make_shared<gnss::BuiltinConstellation>();
  return s;
}

struct Flight {
  earth::Lla start{37.5665 * units::kDeg_rad, 126.978 * units::kDeg_rad, 3000.0};
  Vec3 v_n{150.0, 120.0, -5.0};
  Vec3 r_e(double t_s) const {
    return earth::ecef_from_lla(start) + earth::C_n_e(start.lat, start.lon) * (v_n * t_s);
  }
  Vec3 v_e() const { return earth::C_n_e(start.lat, start.lon) * v_n; }
};

}  // namespace navmc::test
