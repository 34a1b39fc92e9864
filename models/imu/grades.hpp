#pragma once
/// @file grades.hpp
/// IMU grade presets: error parameters of real classes of unit, each term with its value
/// in the unit a data sheet states, the SI value the model uses, and its source. Terms that
/// no source gives are marked as assumptions. Sources and the reasoning behind each choice:
/// shared/data/imu/GRADES.md (datasheets of the Honeywell HG9900 and HG1700, Safran STIM300,
/// Analog Devices ADIS16488A; Groves 2nd ed. companion scripts).
///
/// Bias instability: data sheets quote the minimum of the Allan deviation ("in-run bias
/// stability", IEEE Std 952). The model's coefficient is B = minimum / 0.664, so that a
/// simulated unit's Allan curve bottoms out at the data-sheet figure.

#include <string>
#include <string_view>
#include <vector>

#include "imu/error_model.hpp"

namespace navmc::imu {

/// One term of a preset, as a data sheet states it.
struct PresetTerm {
  std::string key;       ///< e.g. "gyro_arw", "accel_bias_instability"
  double value = 0.0;    ///< in `unit`
  std::string unit;      ///< e.g. "deg/sqrt(h)", "ug", "ppm"
  double si = 0.0;       ///< the value the model uses, SI
  std::string si_unit;   ///< e.g. "rad/sqrt(s)"
  std::string source;    ///< where the number comes from, or why it was assumed
  bool assumed = false;  ///< true: no source gives it; chosen to fit the class
};

struct GradePreset {
  std::string name;
  std::string description;
  std::vector<PresetTerm> terms;
  ImuErrorConfig config;  ///< the terms in SI
};

/// All presets, in order of decreasing grade. Immutable.
const std::vector<GradePreset>& grade_presets();

/// The preset called `name`; throws ConfigError(field, name, "unknown IMU grade preset
/// (one of ...)").
const GradePreset& grade_preset(std::string_view name, const std::string& field = "grade");

}  // namespace navmc::imu
