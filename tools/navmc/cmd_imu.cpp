// navmc imu presets | navmc imu allan: IMU grade presets and the static Allan experiment.

#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "commands.hpp"
#include "outputs.hpp"
#include "core/error.hpp"
#include "engine/imu_allan.hpp"
#include "engine/io/hdf5.hpp"
#include "imu/grades.hpp"
#include "navmc/version.hpp"
#include "core/units.hpp"

namespace navmc::cli {

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

namespace {

// Display units of the Allan report (SI inside; GRADES.md §4 conversions).

constexpr double kArwToDegPerRootHour = units::kRad_deg * 60.0;   // rad/√s -> deg/√h
constexpr double kRateToDegPerHour = units::kRad_deg * 3600.0;    // rad/s -> deg/h
constexpr double kVrwToMpsPerRootHour = 60.0;              // m/s/√s -> m/s/√h
constexpr double kAccelToMicroG = 1.0 / units::kMicroG_mps2;      // m/s² -> µg

// ---- navmc imu presets ------------------------------------------------------------------------

int run_presets(bool json) {
  const auto& presets = imu::grade_presets();
  if (json) {
    std::string out = "{\"presets\": [";
    for (std::size_t i = 0; i < presets.size(); ++i) {
      const imu::GradePreset& p = presets[i];
      out += (i ? ", " : "") + std::string("{\"name\": ") + json_string(p.name) +
             ", \"description\": " + json_string(p.description) + ", \"terms\": [";
      for (std::size_t j = 0; j < p.terms.size(); ++j) {
        const imu::PresetTerm& t = p.terms[j];
        out += (j ? ", " : "") + std::string("{\"key\": ") + json_string(t.key) + ", \"value\": " +
               json_number(t.value) + ", \"unit\": " + json_string(t.unit) + ", \"si\": " + json_number(t.si) +
               ", \"si_unit\": " + json_string(t.si_unit) + ", \"assumed\": " + (t.assumed ? "true" : "false") +
               ", \"source\": " + json_string(t.source) + "}";
      }
      out += "]}";
    }
    std::printf("%s]}\n", out.c_str());
    return 0;
  }
  for (const imu::GradePreset& p : presets) {
    std::printf("%s — %s\n", p.name.c_str(), p.description.c_str());
    for (const imu::PresetTerm& t : p.terms) {
      std::printf("  %-26s %12.6g %-13s = %-12.6g %-14s %s%s\n", t.key.c_str(), t.value, t.unit.c_str(), t.si,
                  t.si_unit.c_str(), t.assumed ? "[assumed] " : "", t.source.c_str());
    }
    std::printf("\n");
  }
  std::printf("Bias instability values are data-sheet Allan minima; the model's coefficient is B = value/0.664.\n");
  return 0;
}

// ---- navmc imu allan --------------------------------------------------------------------------

struct AllanCliOptions {
  std::string grade;
  double hours = 2.0;
  double rate_hz = 100.0;
  std::uint64_t seed = 1;
  bool json = false;
  std::string out;
  bool overwrite = false;
};

struct Quantity {
  const char* key;
  double configured;
  double estimated[3];
};

std::string quantity_json(const Quantity& q) {
  return std::string("\"") + q.key + "\": {\"configured\": " + json_number(q.configured) + ", \"estimated\": [" +
         json_number(q.estimated[0]) + ", " + json_number(q.estimated[1]) + ", " + json_number(q.estimated[2]) +
         "]}";
}

void write_allan_h5(const std::string& path, bool overwrite, const AllanCliOptions& o,
                    const imu::ImuErrorConfig& cfg, const engine::StaticAllanResult& r) {
  io::File f = io::File::create(path, overwrite ? io::Overwrite::yes : io::Overwrite::no);
  io::write_attribute(f, "navmc_version", kVersion);
  io::write_attribute(f, "build_id", kBuildId);
  io::write_attribute(f, "experiment", "static IMU Allan deviation (navmc imu allan)");
  io::write_attribute(f, "grade", o.grade);
  io::write_attribute(f, "hours", o.hours);
  io::write_attribute(f, "rate_hz", o.rate_hz);
  io::write_attribute(f, "seed", static_cast<std::uint64_t>(o.seed));
  io::write_attribute(f, "samples", static_cast<std::int64_t>(r.samples));
  const char* axes[3] = {"x", "y", "z"};
  for (int triad = 0; triad < 2; ++triad) {
    const bool gyro = triad == 0;
    const imu::TriadErrorConfig& c = gyro ? cfg.gyro : cfg.accel;
    const std::string rate_unit = gyro ? "rad/s" : "m/s^2";
    const std::string n_unit = gyro ? "rad/sqrt(s)" : "m/s/sqrt(s)";
    const std::string k_unit = gyro ? "rad/s/sqrt(s)" : "m/s^2/sqrt(s)";
    for (int i = 0; i < 3; ++i) {
      const engine::AxisAllan& a = gyro ? r.gyro[i] : r.accel[i];
      const io::Group g = io::Group::require(f, std::string(gyro ? "/gyro/" : "/accel/") + axes[i]);
      io::write_dataset(g, "tau", std::span<const double>(a.curve.tau_s), {}, "s");
      io::write_dataset(g, "adev", std::span<const double>(a.curve.adev), {}, rate_unit);
      io::write_dataset(g, "clusters", std::span<const std::int64_t>(a.curve.clusters), {}, "1");
      io::write_dataset(g, "cluster_size", std::span<const std::int64_t>(a.curve.cluster_size), {}, "1");
      // IEEE Std 952 coefficients; each has its units in the <name>_units attribute.
      io::write_attribute(g, "N_estimated", a.fit.N);
      io::write_attribute(g, "N_configured", c.noise_density);
      io::write_attribute(g, "N_units", n_unit);
      io::write_attribute(g, "B_estimated", a.fit.B);
      io::write_attribute(g, "B_configured", c.bias_instability);
      io::write_attribute(g, "B_units", rate_unit);
      io::write_attribute(g, "K_estimated", a.fit.K);
      io::write_attribute(g, "K_configured", c.rate_random_walk);
      io::write_attribute(g, "K_units", k_unit);
      io::write_attribute(g, "flicker_tau_min_s", c.flicker_tau_min_s);
      io::write_attribute(g, "flicker_tau_max_s", c.flicker_tau_max_s);
    }
  }
  f.close();
}

int run_allan(const AllanCliOptions& o) {
  const imu::GradePreset& preset = imu::grade_preset(o.grade, "--grade");
  std::error_code exists_ec;  // a path the OS cannot look up is taken as absent; opening it then says why
  if (!o.out.empty() && !o.overwrite && std::filesystem::exists(o.out, exists_ec)) {
    throw ConfigError("-o", o.out, "exists; pass --overwrite to replace it");
  }
  engine::StaticAllanOptions opt;
  opt.hours = o.hours;
  opt.rate_hz = o.rate_hz;
  opt.seed = o.seed;
  const engine::StaticAllanResult r = engine::static_imu_allan(preset.config, opt);
  const imu::ImuErrorConfig& c = preset.config;

  Quantity arw{"arw_deg_per_rt_h", c.gyro.noise_density * kArwToDegPerRootHour, {}};
  Quantity gbi{"bias_instability_deg_per_h", c.gyro.bias_instability * kRateToDegPerHour, {}};
  Quantity vrw{"vrw_m_per_s_per_rt_h", c.accel.noise_density * kVrwToMpsPerRootHour, {}};
  Quantity abi{"bias_instability_ug", c.accel.bias_instability * kAccelToMicroG, {}};
  for (int i = 0; i < 3; ++i) {
    arw.estimated[i] = r.gyro[i].fit.N * kArwToDegPerRootHour;
    gbi.estimated[i] = r.gyro[i].fit.B * kRateToDegPerHour;
    vrw.estimated[i] = r.accel[i].fit.N * kVrwToMpsPerRootHour;
    abi.estimated[i] = r.accel[i].fit.B * kAccelToMicroG;
  }
  if (!o.out.empty()) {  // under a temporary name, renamed once whole
    PendingOutput out(o.out, "-o", o.overwrite);
    write_allan_h5(out.path(), true, o, c, r);
    out.commit();
  }
  if (o.json) {
    std::printf("{\"grade\": %s, \"hours\": %s, \"rate_hz\": %s, \"seed\": %llu, \"gyro\": {%s, %s}, \"accel\": {%s, %s}}\n",
                json_string(o.grade).c_str(), json_number(o.hours).c_str(), json_number(o.rate_hz).c_str(),
                static_cast<unsigned long long>(o.seed), quantity_json(arw).c_str(), quantity_json(gbi).c_str(),
                quantity_json(vrw).c_str(), quantity_json(abi).c_str());
    return 0;
  }
  std::printf("navmc imu allan — %s, static %.3g h at %.6g Hz (%lld samples), seed %llu\n", o.grade.c_str(), o.hours,
              o.rate_hz, static_cast<long long>(r.samples), static_cast<unsigned long long>(o.seed));
  std::printf("  %-28s %12s %12s %12s %12s\n", "", "configured", "x", "y", "z");
  auto row = [](const char* label, const Quantity& q) {
    std::printf("  %-28s %12.5g %12.5g %12.5g %12.5g\n", label, q.configured, q.estimated[0], q.estimated[1],
                q.estimated[2]);
  };
  row("gyro ARW [deg/sqrt(h)]", arw);
  row("gyro bias instab. B [deg/h]", gbi);
  row("accel VRW [m/s/sqrt(h)]", vrw);
  row("accel bias instab. B [ug]", abi);
  std::printf("  (B is the IEEE Std 952 coefficient: the Allan floor is 0.664 B)\n");
  if (!o.out.empty()) std::printf("  Allan curves written to %s\n", o.out.c_str());
  return 0;
}

}  // namespace

void register_imu(CLI::App& app, std::vector<Command>& commands) {
  CLI::App* imu_cmd = app.add_subcommand("imu", "IMU grade presets and error analysis");
  imu_cmd->require_subcommand(1);

  auto presets_json = std::make_shared<bool>(false);
  CLI::App* presets = imu_cmd->add_subcommand("presets", "List the IMU grade presets with units and sources");
  presets->add_flag("--json", *presets_json, "Print one JSON object");
  commands.push_back({presets, [presets_json] { return run_presets(*presets_json); }});

  auto o = std::make_shared<AllanCliOptions>();
  CLI::App* allan = imu_cmd->add_subcommand(
      "allan", "Simulate a static IMU, remove Earth rate and gravity, and fit the Allan deviation per axis");
  allan->add_option("--grade", o->grade, "IMU grade preset (navmc imu presets)")->required();
  allan->add_option("--hours", o->hours, "Length of the static record [h]")->capture_default_str();
  allan->add_option("--rate", o->rate_hz, "IMU sample rate [Hz]")->capture_default_str();
  allan->add_option("--seed", o->seed, "Seed of the IMU's random streams")->capture_default_str();
  allan->add_flag("--json", o->json, "Print one JSON object");
  allan->add_option("-o,--output", o->out, "Write the Allan curves to this HDF5 file");
  allan->add_flag("--overwrite", o->overwrite, "Replace an existing output file");
  commands.push_back({allan, [o] { return run_allan(*o); }});
}

}  // namespace navmc::cli
