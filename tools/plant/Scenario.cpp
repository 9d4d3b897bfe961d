#include "tools/plant/Scenario.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <initializer_list>
#include <optional>
#include <span>
#include <sstream>
#include <utility>

#include "config/BoundedFile.hpp"

namespace qrecover::plant {

ScenarioError::ScenarioError(std::vector<std::string> messages)
    : std::runtime_error([&] {
        std::string all;
        for (const std::string& m : messages) {
          all += (all.empty() ? "" : "\n") + m;
        }
        return all;
      }()),
      messages_(std::move(messages)) {}

namespace {

std::string formatNumber(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

class Errors {
 public:
  explicit Errors(std::string file) : file_(std::move(file)) {}
  void add(const toml::source_region& where, const std::string& message) {
    messages_.push_back(file_ + ":" + std::to_string(where.begin.line) + ":" +
                        std::to_string(where.begin.column) + ": " + message);
  }
  void addFile(const std::string& message) { messages_.push_back(file_ + ": " + message); }
  [[nodiscard]] bool empty() const { return messages_.empty(); }
  std::vector<std::string> take() { return std::move(messages_); }

 private:
  std::string file_;
  std::vector<std::string> messages_;
};

// Reads the keys of one table, remembering which were read, so that finish() can reject the rest.
class TableReader {
 public:
  TableReader(const toml::table* table, std::string name, Errors& errors)
      : table_(table), name_(std::move(name)), errors_(errors) {}

  double number(const char* key, double fallback, double lo, double hi) {
    const toml::node* node = find(key);
    if (node == nullptr) {
      return fallback;
    }
    double value = 0.0;
    if (!asNumber(*node, value)) {
      errors_.add(node->source(), full(key) + " must be a number");
      return fallback;
    }
    if (!(value >= lo && value <= hi)) {
      errors_.add(node->source(), full(key) + " = " + formatNumber(value) +
                                      " is out of range: allowed " + formatNumber(lo) + ".." +
                                      formatNumber(hi));
      return fallback;
    }
    return value;
  }

  // A whole number: `seed = 3.7` is an error, not 3.
  std::int64_t integer(const char* key, std::int64_t fallback, std::int64_t lo, std::int64_t hi) {
    const toml::node* node = find(key);
    if (node == nullptr) {
      return fallback;
    }
    const auto* number = node->as_integer();
    if (number == nullptr) {
      errors_.add(node->source(), full(key) + " must be an integer: allowed " + std::to_string(lo) +
                                      ".." + std::to_string(hi));
      return fallback;
    }
    if (number->get() < lo || number->get() > hi) {
      errors_.add(node->source(), full(key) + " = " + std::to_string(number->get()) +
                                      " is out of range: allowed " + std::to_string(lo) + ".." +
                                      std::to_string(hi));
      return fallback;
    }
    return number->get();
  }

  bool boolean(const char* key, bool fallback) {
    const toml::node* node = find(key);
    if (node == nullptr) {
      return fallback;
    }
    if (const auto* b = node->as_boolean()) {
      return b->get();
    }
    errors_.add(node->source(), full(key) + " must be true or false");
    return fallback;
  }

  std::string choice(const char* key, const std::string& fallback,
                     std::initializer_list<const char*> allowed) {
    return choice(key, fallback, std::span<const char* const>(allowed.begin(), allowed.size()));
  }
  std::string choice(const char* key, const std::string& fallback,
                     std::span<const char* const> allowed) {
    const toml::node* node = find(key);
    if (node == nullptr) {
      return fallback;
    }
    std::string list;
    for (const char* a : allowed) {
      list += (list.empty() ? "\"" : ", \"") + std::string(a) + "\"";
    }
    if (const auto* s = node->as_string()) {
      for (const char* a : allowed) {
        if (s->get() == a) {
          return s->get();
        }
      }
      errors_.add(node->source(),
                  full(key) + " = \"" + s->get() + "\" is not allowed: allowed " + list);
      return fallback;
    }
    errors_.add(node->source(), full(key) + " must be a string: allowed " + list);
    return fallback;
  }

  Eigen::Vector3d vector3(const char* key, const Eigen::Vector3d& fallback, double lo, double hi) {
    std::array<double, 3> v{fallback.x(), fallback.y(), fallback.z()};
    v = numbers(key, v, lo, hi);
    return {v[0], v[1], v[2]};
  }

  // An array of exactly N numbers, each in [lo, hi]; any error leaves the whole fallback.
  template <std::size_t N>
  std::array<double, N> numbers(const char* key, const std::array<double, N>& fallback, double lo,
                                double hi) {
    const toml::node* node = find(key);
    if (node == nullptr) {
      return fallback;
    }
    const std::string shape = full(key) + " must be an array of " + std::to_string(N) + " numbers";
    const auto* array = node->as_array();
    if (array == nullptr || array->size() != N) {
      errors_.add(node->source(), shape);
      return fallback;
    }
    std::array<double, N> v{};
    for (std::size_t i = 0; i < N; ++i) {
      const toml::node* item = array->get(i);
      if (item == nullptr || !asNumber(*item, v[i])) {
        errors_.add(node->source(), shape);
        return fallback;
      }
      if (!(v[i] >= lo && v[i] <= hi)) {
        errors_.add(item->source(), full(key) + "[" + std::to_string(i) +
                                        "] = " + formatNumber(v[i]) + " is out of range: allowed " +
                                        formatNumber(lo) + ".." + formatNumber(hi));
        return fallback;
      }
    }
    return v;
  }

  // Marks a key as known without reading it (sub-tables read by their own reader).
  void known(const char* key) { read_.emplace_back(key); }
  [[nodiscard]] const toml::node* node(const char* key) { return find(key); }

  void finish() {
    if (table_ == nullptr) {
      return;
    }
    for (auto&& [key, value] : *table_) {
      bool seen = false;
      for (const std::string& r : read_) {
        seen = seen || r == key.str();
      }
      if (!seen) {
        errors_.add(key.source(), "unknown key " + full(std::string(key.str()).c_str()));
      }
    }
  }

 private:
  static bool asNumber(const toml::node& node, double& value) {
    if (const auto* f = node.as_floating_point()) {
      value = f->get();
      return true;
    }
    if (const auto* i = node.as_integer()) {
      value = static_cast<double>(i->get());
      return true;
    }
    return false;
  }
  const toml::node* find(const char* key) {
    read_.emplace_back(key);
    return table_ == nullptr ? nullptr : table_->get(key);
  }
  [[nodiscard]] std::string full(const char* key) const {
    return name_.empty() ? std::string(key) : name_ + "." + key;
  }

  const toml::table* table_;
  std::string name_;
  Errors& errors_;
  std::vector<std::string> read_;
};

const toml::table* subTable(const toml::table& root, const char* name, Errors& errors) {
  const toml::node* node = root.get(name);
  if (node == nullptr) {
    return nullptr;
  }
  if (const auto* t = node->as_table()) {
    return t;
  }
  errors.add(node->source(), std::string(name) + " must be a table");
  return nullptr;
}

void readRun(TableReader r, Scenario& s) {
  const std::string mode = r.choice("mode", "free", {"hover", "tilt_sweep", "free"});
  s.mode = mode == "hover"        ? RunMode::kHover
           : mode == "tilt_sweep" ? RunMode::kTiltSweep
                                  : RunMode::kFree;
  s.duration_s = r.number("duration_s", s.duration_s, 0.001, 3600.0);
  s.hover_command = r.boolean("hover_command", s.hover_command);
  s.command = r.number("command", s.command, 0.0, 1.0);
  r.finish();
}

void readFaults(const toml::table* table, Errors& errors, Scenario& s) {
  TableReader r(table, "faults", errors);
  r.known("event");
  const toml::node* events = table == nullptr ? nullptr : table->get("event");
  if (events != nullptr) {
    const auto* array = events->as_array();
    if (array == nullptr || !array->is_array_of_tables()) {
      errors.add(events->source(), "faults.event must be an array of tables ([[faults.event]])");
    } else {
      // In FaultKind's order: the index is the kind.
      static constexpr const char* kKinds[] = {
          "esc_silent",          "esc_resume",    "esc_errors",   "esc_reboot",
          "imu_who_am_i",        "imu_frozen",    "imu_unfrozen", "imu_bad_headers",
          "imu_transfer_errors", "imu_overflow",  "imu_clipping", "imu_invalid_samples",
          "can_error_frames",    "can_link_down", "can_link_up",  "can_flood",
          "setpoint_stop",       "loop_stall",    "motor_thrust"};
      for (const toml::node& item : *array) {
        TableReader e(item.as_table(), "faults.event", errors);
        FaultEvent event;
        event.at_s = e.number("at_s", 0.0, -3600.0, 3600.0);
        const std::string kind = e.choice("kind", kKinds[0], kKinds);
        for (std::size_t i = 0; i < std::size(kKinds); ++i) {
          if (kind == kKinds[i]) {
            event.kind = static_cast<FaultKind>(i);
          }
        }
        event.motor = static_cast<int>(e.integer("motor", 1, 1, 4));
        event.count = static_cast<int>(e.integer("count", 1, 1, 100000));
        event.value = static_cast<int>(e.integer("value", 0, 0, 255));
        event.scale = e.number("scale", event.scale, 0.0, kMaxMotorThrustScale);
        e.finish();
        s.faults.push_back(event);
      }
      std::stable_sort(s.faults.begin(), s.faults.end(),
                       [](const FaultEvent& a, const FaultEvent& b) { return a.at_s < b.at_s; });
    }
  }
  r.finish();
}

void readScene(const toml::table* table, Errors& errors, Scenario& s) {
  TableReader r(table, "scene", errors);
  s.ground = r.boolean("ground", s.ground);
  r.known("wall");
  if (const toml::node* walls = table == nullptr ? nullptr : table->get("wall")) {
    const auto* array = walls->as_array();
    if (array == nullptr || !array->is_array_of_tables()) {
      errors.add(walls->source(), "scene.wall must be an array of tables ([[scene.wall]])");
    } else {
      for (const toml::node& item : *array) {
        TableReader w(item.as_table(), "scene.wall", errors);
        const Eigen::Vector3d point = w.vector3("point_m", Eigen::Vector3d::Zero(), -1e4, 1e4);
        const Eigen::Vector3d normal =
            w.vector3("normal", Eigen::Vector3d(-1.0, 0.0, 0.0), -1.0, 1.0);
        if (normal.norm() < 1e-6) {
          errors.add(item.source(), "scene.wall.normal must not be zero");
        } else {
          s.walls.push_back(Scene::wall(point, normal));
        }
        w.finish();
      }
    }
  }
  r.finish();
}

void readInitial(TableReader r, Scenario& s) {
  s.position_m = r.vector3("position_m", s.position_m, -1e4, 1e4);
  s.velocity_m_s = r.vector3("velocity_m_s", s.velocity_m_s, -50.0, 50.0);
  s.attitude_rad = r.vector3("attitude_deg", s.attitude_rad / kDegToRad, -180.0, 180.0) * kDegToRad;
  s.rate_rad_s = r.vector3("rate_deg_s", s.rate_rad_s / kDegToRad, -5000.0, 5000.0) * kDegToRad;
  r.finish();
}

void readTiltSweep(TableReader r, Scenario& s) {
  TiltSweepParams& t = s.tilt_sweep;
  t.roll_amplitude_rad =
      r.number("roll_amplitude_deg", t.roll_amplitude_rad / kDegToRad, 0.0, 180.0) * kDegToRad;
  t.roll_frequency_hz = r.number("roll_frequency_hz", t.roll_frequency_hz, 0.0, 50.0);
  t.pitch_amplitude_rad =
      r.number("pitch_amplitude_deg", t.pitch_amplitude_rad / kDegToRad, 0.0, 89.0) * kDegToRad;
  t.pitch_frequency_hz = r.number("pitch_frequency_hz", t.pitch_frequency_hz, 0.0, 50.0);
  r.finish();
}

void readPhysics(TableReader r, QuadrotorParams& p) {
  p.mass.mass_kg = r.number("mass_kg", p.mass.mass_kg, 0.05, 10.0);
  const Eigen::Vector3d inertia =
      r.vector3("inertia_kg_m2", p.mass.inertia_kg_m2.diagonal(), 1e-6, 1.0);
  p.mass.inertia_kg_m2 = inertia.asDiagonal();
  p.gravity_m_s2 = r.number("gravity_m_s2", p.gravity_m_s2, 0.0, 20.0);
  p.max_substep_s = r.number("max_substep_s", p.max_substep_s, 1e-6, 0.01);
  ContactParams& c = p.contact;
  c.stiffness = r.number("k", c.stiffness, 1.0, 1e9);
  c.exponent = r.number("n", c.exponent, 1.0, 2.0);
  c.restitution = r.number("e", c.restitution, 0.05, 0.95);
  c.friction = r.number("mu", c.friction, 0.0, 2.0);
  c.slip_speed_m_s = r.number("slip_speed_m_s", c.slip_speed_m_s, 1e-4, 1.0);
  c.ring_radius_m = r.number("ring_radius_m", c.ring_radius_m, 0.0, 0.5);
  if (r.node("ring_z_m") != nullptr) {
    c.ring_z_m = r.number("ring_z_m", 0.0, -0.2, 0.2);
  }
  p.motor_thrust_scale = r.numbers("motor_thrust_scale", p.motor_thrust_scale, kMinMotorThrustScale,
                                   kMaxMotorThrustScale);
  p.cg_offset_body_m = r.vector3("cg_offset_m", p.cg_offset_body_m, -0.05, 0.05);
  MotorParams& m = p.motor;
  m.arm_length_m = r.number("arm_length_m", m.arm_length_m, 0.01, 1.0);
  m.rotor_plane_z_m = r.number("rotor_plane_z_m", m.rotor_plane_z_m, -0.2, 0.2);
  m.max_thrust_n = r.number("max_thrust_n", m.max_thrust_n, 0.1, 200.0);
  m.max_speed_rpm = r.number("max_speed_rpm", m.max_speed_rpm, 1000.0, 100000.0);
  m.nominal_voltage_v = r.number("nominal_voltage_v", m.nominal_voltage_v, 1.0, 60.0);
  m.time_constant_up_s = r.number("motor_tau_up_s", m.time_constant_up_s, 1e-4, 1.0);
  m.time_constant_down_s = r.number("motor_tau_down_s", m.time_constant_down_s, 1e-4, 1.0);
  m.yaw_moment_coefficient_m = r.number("yaw_moment_m", m.yaw_moment_coefficient_m, 0.0, 0.1);
  m.stop_speed_rpm = r.number("stop_speed_rpm", m.stop_speed_rpm, 0.0, 10000.0);
  m.restart_delay_s = r.number("restart_delay_s", m.restart_delay_s, 0.0, 5.0);
  DragParams& d = p.drag;
  d.linear_n_per_m_s = r.number("drag_linear_n_per_m_s", d.linear_n_per_m_s, 0.0, 10.0);
  d.quadratic_n_per_m2_s2 =
      r.number("drag_quadratic_n_per_m2_s2", d.quadratic_n_per_m2_s2, 0.0, 10.0);
  d.rotational_n_m_per_rad_s =
      r.number("drag_rotational_n_m_per_rad_s", d.rotational_n_m_per_rad_s, 0.0, 1.0);
  d.rotor_n_per_rad_s_m_s =
      r.number("drag_rotor_n_per_rad_s_m_s", d.rotor_n_per_rad_s_m_s, 0.0, 1e-3);
  BatteryParams& b = p.battery;
  b.capacity_mah = r.number("battery_capacity_mah", b.capacity_mah, 10.0, 100000.0);
  b.internal_resistance_ohm =
      r.number("battery_resistance_ohm", b.internal_resistance_ohm, 0.0, 1.0);
  b.initial_soc = r.number("battery_soc", b.initial_soc, 0.0, 1.0);
  b.full_speed_power_w = r.number("rotor_full_speed_power_w", b.full_speed_power_w, 0.0, 10000.0);
  b.idle_current_a = r.number("idle_current_a", b.idle_current_a, 0.0, 20.0);
  r.finish();
}

void readImu(TableReader r, Scenario& s) {
  ImuParams& i = s.imu;
  s.imu_seed = static_cast<std::uint64_t>(r.integer("seed", 1, 0, 9'000'000'000'000'000));
  i.odr_hz = r.number("odr_hz", i.odr_hz, 1000.0, 8000.0);
  s.imu_odr_error_ppm = r.number("odr_error_ppm", s.imu_odr_error_ppm, -10000.0, 10000.0);
  i.lever_arm_body_m = r.vector3("lever_arm_m", i.lever_arm_body_m, -0.5, 0.5);
  const Eigen::Vector3d mount =
      r.vector3("mounting_rpy_deg", Eigen::Vector3d::Zero(), -180.0, 180.0) * kDegToRad;
  i.body_from_sensor = quaternionFromEuler(mount.x(), mount.y(), mount.z()).toRotationMatrix();
  i.noise_enabled = r.boolean("noise", i.noise_enabled);
  i.accel_noise_density_m_s2_rthz =
      r.number("accel_noise_ug_rthz", i.accel_noise_density_m_s2_rthz / (1e-6 * kStandardGravity),
               0.0, 10000.0) *
      1e-6 * kStandardGravity;
  i.gyro_noise_density_rad_s_rthz =
      r.number("gyro_noise_dps_rthz", i.gyro_noise_density_rad_s_rthz / kDegToRad, 0.0, 1.0) *
      kDegToRad;
  i.accel_bias_m_s2 =
      r.vector3("accel_bias_mg", i.accel_bias_m_s2 / (1e-3 * kStandardGravity), -2000.0, 2000.0) *
      1e-3 * kStandardGravity;
  i.gyro_bias_rad_s =
      r.vector3("gyro_bias_dps", i.gyro_bias_rad_s / kDegToRad, -100.0, 100.0) * kDegToRad;
  i.accel_scale_error = r.vector3("accel_scale_error", i.accel_scale_error, -0.2, 0.2);
  i.gyro_scale_error = r.vector3("gyro_scale_error", i.gyro_scale_error, -0.2, 0.2);
  i.vibration_accel_m_s2_at_max_speed =
      r.number("vibration_m_s2", i.vibration_accel_m_s2_at_max_speed, 0.0, 200.0);
  r.finish();
}

Scenario build(const toml::table& root, const std::string& source_name) {
  Errors errors(source_name);
  Scenario s;
  s.source = source_name;
  TableReader top(&root, "", errors);
  for (const char* name :
       {"run", "scene", "initial", "impact", "tilt_sweep", "physics", "imu", "faults"}) {
    top.known(name);
  }
  top.finish();
  readRun(TableReader(subTable(root, "run", errors), "run", errors), s);
  readScene(subTable(root, "scene", errors), errors, s);
  readInitial(TableReader(subTable(root, "initial", errors), "initial", errors), s);
  {
    TableReader impact(subTable(root, "impact", errors), "impact", errors);
    s.impact_gap_m = impact.number("gap_m", s.impact_gap_m, 0.0, 100.0);
    impact.finish();
  }
  readTiltSweep(TableReader(subTable(root, "tilt_sweep", errors), "tilt_sweep", errors), s);
  readPhysics(TableReader(subTable(root, "physics", errors), "physics", errors), s.physics);
  readImu(TableReader(subTable(root, "imu", errors), "imu", errors), s);
  readFaults(subTable(root, "faults", errors), errors, s);
  s.tilt_sweep.position_m = s.position_m;
  s.tilt_sweep.yaw_rad = s.attitude_rad.z();
  s.imu.max_speed_rad_s = s.physics.motor.maxSpeedRadS();
  if (s.impact_gap_m >= 0.0 && s.walls.empty()) {
    errors.addFile("impact.gap_m needs a [[scene.wall]]");
  }
  if (!errors.empty()) {
    throw ScenarioError(errors.take());
  }
  return s;
}

toml::table parseRoot(std::string_view text, const std::string& source_name) {
  try {
    return toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    Errors errors(source_name);
    errors.add(e.source(), std::string(e.description()));
    throw ScenarioError(errors.take());
  }
}

}  // namespace

Scenario parseScenario(std::string_view text, const std::string& source_name) {
  return build(parseRoot(text, source_name), source_name);
}

Scenario loadScenario(const std::string& path) {
  std::string error;
  const std::optional<std::string> text =
      config::readBoundedRegularFile(path, config::kMaxConfigBytes, error);
  if (!text) {
    throw ScenarioError({path + ": " + error});
  }
  const toml::table root = parseRoot(*text, path);
  if (root.empty()) {
    // Every default is a vehicle at rest in an empty scene: a file that says nothing is a
    // mistake (the wrong path, a truncated copy), not a scenario.
    throw ScenarioError({path + ": empty: a scenario file sets at least one table or key"});
  }
  return build(root, path);
}

}  // namespace qrecover::plant
