#include "imu/grades.hpp"

#include <numbers>

#include "core/error.hpp"
#include "core/units.hpp"

namespace navmc::imu {
namespace {


struct Unit {
  const char* name;
  double to_si;
  const char* si_name;
};
// Conversions (GRADES.md §4).
constexpr Unit kDegPerRootHour{"deg/sqrt(h)", units::kDegPerRootHour_radprts, "rad/sqrt(s)"};
constexpr Unit kDegPerHour{"deg/h", units::kDegPerHour_radps, "rad/s"};
constexpr Unit kDegPerSecond{"deg/s", units::kDeg_rad, "rad/s"};
constexpr Unit kMpsPerRootHour{"m/s/sqrt(h)", 1.0 / 60.0, "m/s/sqrt(s)"};
constexpr Unit kMicroGPerRootHz{"ug/sqrt(Hz)", units::kMicroG_mps2, "m/s/sqrt(s)"};
constexpr Unit kMicroG{"ug", units::kMicroG_mps2, "m/s^2"};
constexpr Unit kMilliG{"mg", units::kMilliG_mps2, "m/s^2"};
constexpr Unit kPpm{"ppm", units::kPpm, "-"};
constexpr Unit kMilliRad{"mrad", 1e-3, "rad"};
constexpr Unit kDegree{"deg", units::kDeg_rad, "rad"};
constexpr Unit kDegPerHourPerG{"deg/h/g", units::kDegPerHour_radps / units::kStandardGravity, "rad/s/(m/s^2)"};
constexpr Unit kRadPerSecond{"rad/s", 1.0, "rad/s"};
constexpr Unit kMps2{"m/s^2", 1.0, "m/s^2"};

constexpr double kAdevMinToB = 1.0 / 0.664;  // IEEE Std 952: ADEV floor = 0.664 B

/// Builds a preset term by term; each setter fills the SI field of the config.
class Builder {
 public:
  Builder(std::string name, std::string description) {
    p_.name = std::move(name);
    p_.description = std::move(description);
  }
  Builder& term(const char* key, double value, const Unit& u, double& field, const char* source,
                bool assumed = false, double extra_factor = 1.0) {
    const double si = value * u.to_si * extra_factor;
    field = si;
    p_.terms.push_back({key, value, u.name, si, u.si_name, source, assumed});
    return *this;
  }
  ImuErrorConfig& cfg() { return p_.config; }
  GradePreset build() { return std::move(p_); }

 private:
  GradePreset p_;
};

constexpr const char* kAssumedForClass = "assumption: no source gives it; chosen to fit the class";

std::vector<GradePreset> make_presets() {
  std::vector<GradePreset> out;
  {
    Builder b("navigation", "navigation grade, ring-laser gyros (Honeywell HG9900 class)");
    auto& g = b.cfg().gyro;
    auto& a = b.cfg().accel;
    const char* hg9900 = "Honeywell HG9900 brochure N61-1638-000-000 (via NavToolkit hg9900_model)";
    b.term("gyro_arw", 0.002, kDegPerRootHour, g.noise_density, hg9900)
        .term("gyro_bias_instability", 0.0035, kDegPerHour, g.bias_instability, hg9900, false, kAdevMinToB)
        .term("gyro_bias_repeatability", 0.0035, kDegPerHour, g.bias_repeatability, kAssumedForClass, true)
        .term("gyro_scale_factor", 5.0, kPpm, g.scale_factor, hg9900)
        .term("gyro_misalignment", 0.1, kMilliRad, g.misalignment_rad, kAssumedForClass, true)
        .term("accel_vrw", 20.0, kMicroGPerRootHz, a.noise_density,
              "assumption: HG9900 lists none; Groves 2nd ed. aviation-grade demo value", true)
        .term("accel_bias_instability", 25.0, kMicroG, a.bias_instability, hg9900, false, kAdevMinToB)
        .term("accel_bias_repeatability", 25.0, kMicroG, a.bias_repeatability, kAssumedForClass, true)
        .term("accel_scale_factor", 100.0, kPpm, a.scale_factor, hg9900)
        .term("accel_misalignment", 0.1, kMilliRad, a.misalignment_rad, kAssumedForClass, true);
    out.push_back(b.build());
  }
  {
    Builder b("tactical_rlg", "tactical grade, ring-laser gyros (Honeywell HG1700 class, F-16 EGI class)");
    auto& g = b.cfg().gyro;
    auto& a = b.cfg().accel;
    const char* hg1700 = "Honeywell HG1700 brochure N61-1619-000-001 (via NavToolkit hg1700_model)";
    b.term("gyro_arw", 0.125, kDegPerRootHour, g.noise_density, hg1700)
        .term("gyro_bias_instability", 1.0, kDegPerHour, g.bias_instability, hg1700, false, kAdevMinToB)
        .term("gyro_bias_repeatability", 1.0, kDegPerHour, g.bias_repeatability, kAssumedForClass, true)
        .term("gyro_scale_factor", 150.0, kPpm, g.scale_factor, kAssumedForClass, true)
        .term("gyro_misalignment", 0.5, kMilliRad, g.misalignment_rad, kAssumedForClass, true)
        .term("accel_vrw", 0.0198, kMpsPerRootHour, a.noise_density, "HG1700 0.065 ft/s/sqrt(h) max (via NavToolkit)")
        .term("accel_bias_instability", 0.05, kMilliG, a.bias_instability, kAssumedForClass, true, kAdevMinToB)
        .term("accel_bias_repeatability", 1.0, kMilliG, a.bias_repeatability, hg1700)
        .term("accel_scale_factor", 300.0, kPpm, a.scale_factor, kAssumedForClass, true)
        .term("accel_misalignment", 0.5, kMilliRad, a.misalignment_rad, kAssumedForClass, true);
    out.push_back(b.build());
  }
  {
    Builder b("tactical_mems", "tactical grade MEMS (Safran STIM300 class, radar-nose IMU class)");
    auto& g = b.cfg().gyro;
    auto& a = b.cfg().accel;
    const char* stim = "Safran STIM300 datasheet rev 9 (via NavToolkit stim300_model)";
    b.term("gyro_arw", 0.15, kDegPerRootHour, g.noise_density, stim)
        .term("gyro_bias_instability", 0.5, kDegPerHour, g.bias_instability, stim, false, kAdevMinToB)
        .term("gyro_bias_repeatability", 5.0, kDegPerHour, g.bias_repeatability,
              "assumption: STIM300 gives 5 deg/h bias over static temperature, not a turn-on figure", true)
        .term("gyro_scale_factor", 500.0, kPpm, g.scale_factor, stim)
        .term("gyro_misalignment", 1.0, kMilliRad, g.misalignment_rad, stim)
        .term("accel_vrw", 0.06, kMpsPerRootHour, a.noise_density, stim)
        .term("accel_bias_instability", 0.05, kMilliG, a.bias_instability, stim, false, kAdevMinToB)
        .term("accel_bias_repeatability", 0.75, kMilliG, a.bias_repeatability, stim)
        .term("accel_scale_factor", 300.0, kPpm, a.scale_factor, stim)
        .term("accel_misalignment", 1.0, kMilliRad, a.misalignment_rad, stim)
        .term("gyro_g_sensitivity", 1.0, kDegPerHourPerG, b.cfg().gyro_g_sensitivity, stim);
    out.push_back(b.build());
  }
  {
    Builder b("industrial_mems", "industrial MEMS (Analog Devices ADIS16488A class)");
    auto& g = b.cfg().gyro;
    auto& a = b.cfg().accel;
    const char* adi = "ADIS16488A data sheet, front page";
    const char* recalled = "assumption: recalled from the ADIS16488A data sheet, not read from a stored copy";
    b.term("gyro_arw", 0.26, kDegPerRootHour, g.noise_density, adi)
        .term("gyro_bias_instability", 5.1, kDegPerHour, g.bias_instability, adi, false, kAdevMinToB)
        .term("gyro_bias_repeatability", 0.2, kDegPerSecond, g.bias_repeatability, recalled, true)
        .term("gyro_scale_factor", 1000.0, kPpm, g.scale_factor, kAssumedForClass, true)
        .term("gyro_misalignment", 0.05, kDegree, g.misalignment_rad, "ADIS16488A +-0.05 deg orthogonal alignment")
        .term("accel_vrw", 0.029, kMpsPerRootHour, a.noise_density, recalled, true)
        .term("accel_bias_instability", 0.1, kMilliG, a.bias_instability, recalled, true, kAdevMinToB)
        .term("accel_bias_repeatability", 16.0, kMilliG, a.bias_repeatability, recalled, true)
        .term("accel_scale_factor", 1000.0, kPpm, a.scale_factor, kAssumedForClass, true)
        .term("accel_misalignment", 0.05, kDegree, a.misalignment_rad, "ADIS16488A +-0.05 deg orthogonal alignment");
    out.push_back(b.build());
  }
  {
    Builder b("consumer", "consumer MEMS (Groves 2nd ed. consumer-grade demo values)");
    auto& g = b.cfg().gyro;
    auto& a = b.cfg().accel;
    const char* groves = "Groves 2nd ed. companion script Inertial_Demo_3.m (consumer grade)";
    b.term("gyro_arw", 1.0, kDegPerRootHour, g.noise_density, groves)
        .term("gyro_bias_instability", 20.0, kDegPerHour, g.bias_instability, kAssumedForClass, true, kAdevMinToB)
        .term("gyro_bias_repeatability", 180.0, kDegPerHour, g.bias_repeatability, groves)
        .term("gyro_scale_factor", 40000.0, kPpm, g.scale_factor, groves)
        .term("gyro_misalignment", 5.0, kMilliRad, g.misalignment_rad, kAssumedForClass, true)
        .term("gyro_quantization", 2e-3, kRadPerSecond, g.quantization, groves)
        .term("accel_vrw", 1000.0, kMicroGPerRootHz, a.noise_density, groves)
        .term("accel_bias_instability", 0.5, kMilliG, a.bias_instability, kAssumedForClass, true, kAdevMinToB)
        .term("accel_bias_repeatability", 9.0, kMilliG, a.bias_repeatability, groves)
        .term("accel_scale_factor", 50000.0, kPpm, a.scale_factor, groves)
        .term("accel_misalignment", 5.0, kMilliRad, a.misalignment_rad, kAssumedForClass, true)
        .term("accel_quantization", 0.1, kMps2, a.quantization, groves)
        .term("gyro_g_sensitivity", 30.0, kDegPerHourPerG, b.cfg().gyro_g_sensitivity, groves);
    out.push_back(b.build());
  }
  return out;
}

}  // namespace

const std::vector<GradePreset>& grade_presets() {
  static const std::vector<GradePreset> presets = make_presets();
  return presets;
}

const GradePreset& grade_preset(std::string_view name, const std::string& field) {
  std::string names;
  for (const GradePreset& p : grade_presets()) {
    if (p.name == name) return p;
    names += (names.empty() ? "" : ", ") + p.name;
  }
  throw ConfigError(field, std::string(name), "unknown IMU grade preset (one of " + names + ")");
}

}  // namespace navmc::imu
