#include "tools/montecarlo/Shard.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "config/ShippedConfigFile.hpp"
#include "control/GuardTableFormat.hpp"
#include "telemetry/BuildInfo.hpp"

namespace qrecover::montecarlo {
namespace {

constexpr const char* kMagic = "qrecover-montecarlo shard 1";

// "fnv1a64:" and 16 hex digits of a file's bytes, as the daemon's Info_ gives its config's.
std::string fileHash(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return "unreadable";
  }
  std::ostringstream bytes;
  bytes << in.rdbuf();
  const std::string data = bytes.str();
  char text[32];
  std::snprintf(text, sizeof text, "fnv1a64:%016llx",
                static_cast<unsigned long long>(control::fnv1a64(data.data(), data.size())));
  return text;
}

// A number that reads back bit for bit.
std::string exact(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

// The draw's inputs, compared as text at the merge with what this build draws.
std::string inputsOf(const EnvelopeSample& s) {
  std::string text;
  const auto add = [&text](double v) { text += " " + exact(v); };
  for (const double v : {s.speed_m_s, s.incidence_deg, s.rotor_plane_z_m, s.yaw_deg, s.lead_s,
                         s.stiffness_n_m, s.restitution, s.friction}) {
    add(v);
  }
  for (const double v : s.inertia_scale) {
    add(v);
  }
  for (const double v : {s.tau_up_scale, s.tau_down_scale, s.imu_odr_error_ppm}) {
    add(v);
  }
  text += " " + std::to_string(s.imu_seed);
  for (const double v : {s.roll_deg, s.pitch_deg}) {
    add(v);
  }
  for (const double v : s.rate_deg_s) {
    add(v);
  }
  add(s.weak_motor);
  add(s.weak_motor_scale);
  add(s.mass_scale);
  for (const double v : s.cg_offset_m) {
    add(v);
  }
  add(s.hit_height_m);
  return text;
}

std::string outcomeOf(const RunOutcome& r) {
  return " " + std::to_string(int{r.armed}) + " " + std::to_string(int{r.impact}) + " " +
         exact(r.impact_s) + " " + std::to_string(int{r.recovered}) + " " +
         std::to_string(int{r.crashed}) + " " + exact(r.time_to_target_s) + " " +
         exact(r.altitude_lost_m) + " " + exact(r.peak_tilt_deg) + " " + exact(r.peak_rate_deg_s) +
         " " + std::to_string(r.wall_contacts) + " " + exact(r.end_tilt_deg) + " " +
         exact(r.end_rate_deg_s) + " " + std::to_string(int{r.early_alarm}) + " " +
         std::to_string(int{r.detected}) + " " + exact(r.detection_delay_s) + " " +
         (r.modes.empty() ? std::string("-") : r.modes);
}

std::string outcomeOf(const FreeAirResult& r) {
  return " " + std::to_string(int{r.armed}) + " " + std::to_string(r.collision_events) + " " +
         std::to_string(r.false_alarms) + " " + std::to_string(int{r.contact}) + " " +
         exact(r.peak_residual_m_s2) + " " + exact(r.peak_rate_deg_s) + " " +
         exact(r.peak_tilt_deg);
}

// Reads the tokens of one line, naming the file and the line in what it throws.
class LineReader {
 public:
  LineReader(const std::filesystem::path& path, std::size_t number, const std::string& line)
      : where_(path.string() + ":" + std::to_string(number)), in_(line) {}

  std::string word() {
    std::string w;
    if (!(in_ >> w)) {
      fail("the line ends early");
    }
    return w;
  }
  double number() {
    const std::string w = word();
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(w, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != w.size()) {
      fail("'" + w + "' is not a number");
    }
    return v;
  }
  std::uint64_t whole() {
    const std::string w = word();
    std::uint64_t v = 0;
    const auto [end, error] = std::from_chars(w.data(), w.data() + w.size(), v);
    if (error != std::errc{} || end != w.data() + w.size()) {
      fail("'" + w + "' is not a whole number");
    }
    return v;
  }
  bool flag() { return whole() != 0; }
  void expect(const std::string& w) {
    if (word() != w) {
      fail("'" + w + "' expected");
    }
  }
  std::string rest() {
    std::string r;
    std::getline(in_ >> std::ws, r);
    return r;
  }
  /// The inputs' text as inputsOf() writes it (up to the word `until`).
  std::string inputs(const std::string& until) {
    std::string text;
    for (std::string w = word(); w != until; w = word()) {
      text += " " + w;
    }
    return text;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error(where_ + ": " + what);
  }

 private:
  std::string where_;
  std::istringstream in_;
};

RunOutcome readOutcome(LineReader& in) {
  RunOutcome r;
  r.armed = in.flag();
  r.impact = in.flag();
  r.impact_s = in.number();
  r.recovered = in.flag();
  r.crashed = in.flag();
  r.time_to_target_s = in.number();
  r.altitude_lost_m = in.number();
  r.peak_tilt_deg = in.number();
  r.peak_rate_deg_s = in.number();
  r.wall_contacts = static_cast<int>(in.whole());
  r.end_tilt_deg = in.number();
  r.end_rate_deg_s = in.number();
  r.early_alarm = in.flag();
  r.detected = in.flag();
  r.detection_delay_s = in.number();
  r.modes = in.word();
  if (r.modes == "-") {
    r.modes.clear();
  }
  return r;
}

FreeAirResult readFreeAir(LineReader& in) {
  FreeAirResult r;
  r.armed = in.flag();
  r.collision_events = static_cast<int>(in.whole());
  r.false_alarms = static_cast<int>(in.whole());
  r.contact = in.flag();
  r.peak_residual_m_s2 = in.number();
  r.peak_rate_deg_s = in.number();
  r.peak_tilt_deg = in.number();
  return r;
}

void readCampaignLine(LineReader& in, Campaign& c) {
  const std::string key = in.word();
  if (key == "seed") {
    c.seed = in.whole();
  } else if (key == "runs") {
    c.runs = in.whole();
  } else if (key == "no_collision_runs") {
    c.free_air_runs = in.whole();
  } else if (key == "vehicle") {
    c.vehicle = in.word();
  } else if (key == "config") {
    c.config_hash = in.word();
  } else if (key == "guard_table") {
    c.guard_table_hash = in.word();
  } else if (key == "version") {
    c.version = in.rest();
  } else {
    in.fail("unknown campaign key '" + key + "'");
  }
}

// The first field in which two campaigns differ, as "key: a / b".
std::string campaignDifference(const Campaign& a, const Campaign& b) {
  const auto differ = [](const char* key, const std::string& x, const std::string& y) {
    return x == y ? std::string() : std::string(key) + " " + x + " against " + y;
  };
  for (const std::string& d :
       {differ("seed", std::to_string(a.seed), std::to_string(b.seed)),
        differ("runs", std::to_string(a.runs), std::to_string(b.runs)),
        differ("no_collision_runs", std::to_string(a.free_air_runs),
               std::to_string(b.free_air_runs)),
        differ("vehicle", a.vehicle, b.vehicle), differ("config", a.config_hash, b.config_hash),
        differ("guard_table", a.guard_table_hash, b.guard_table_hash),
        differ("version", a.version, b.version)}) {
    if (!d.empty()) {
      return d;
    }
  }
  return {};
}

std::string shardName(const Shard& s) {
  return std::to_string(s.index) + "/" + std::to_string(s.count);
}

}  // namespace

std::optional<Shard> parseShard(std::string_view text) {
  const std::size_t slash = text.find('/');
  if (slash == std::string_view::npos) {
    return std::nullopt;
  }
  Shard s;
  const auto whole = [](std::string_view part, std::size_t& v) {
    const auto [end, error] = std::from_chars(part.data(), part.data() + part.size(), v);
    return !part.empty() && error == std::errc{} && end == part.data() + part.size();
  };
  if (!whole(text.substr(0, slash), s.index) || !whole(text.substr(slash + 1), s.count) ||
      s.count == 0 || s.index >= s.count) {
    return std::nullopt;
  }
  return s;
}

Campaign campaignOf(const SweepSpec& spec, bool nominal) {
  const config::Config config = strategyConfig(true);
  const std::filesystem::path file = config::shippedConfigFile();
  return {.seed = spec.seed,
          .runs = spec.runs,
          .free_air_runs = spec.free_air_runs,
          .vehicle = nominal ? "nominal" : "imperfect",
          .config_hash = fileHash(file),
          .guard_table_hash = fileHash(file.parent_path() / config.reachability.guard_table),
          .version = telemetry::kSoftwareVersion};
}

EnvelopeRanges rangesOf(const Campaign& campaign) {
  return campaign.vehicle == "nominal" ? EnvelopeRanges::nominalVehicle() : EnvelopeRanges{};
}

std::string formatShard(const Campaign& c, const Shard& shard, const SweepResult& sweep) {
  std::string text = std::string(kMagic) + "\n";
  text += "campaign seed " + std::to_string(c.seed) + "\n";
  text += "campaign runs " + std::to_string(c.runs) + "\n";
  text += "campaign no_collision_runs " + std::to_string(c.free_air_runs) + "\n";
  text += "campaign vehicle " + c.vehicle + "\n";
  text += "campaign config " + c.config_hash + "\n";
  text += "campaign guard_table " + c.guard_table_hash + "\n";
  text += "campaign version " + c.version + "\n";
  text += "shard " + shardName(shard) + "\n";
  for (const SampleRuns& r : sweep.collisions) {
    text += "c " + std::to_string(r.sample.index) + " in" + inputsOf(r.sample) + " rec" +
            outcomeOf(r.recovery) + " base" + outcomeOf(r.baseline) + "\n";
  }
  for (const FreeAirRun& r : sweep.free_air) {
    text += "f " + std::to_string(r.sample.index) + " in" + inputsOf(r.sample) + " out" +
            outcomeOf(r.result) + "\n";
  }
  text += "end " + std::to_string(sweep.collisions.size()) + " " +
          std::to_string(sweep.free_air.size()) + "\n";
  return text;
}

ShardFile readShard(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) {
    throw std::runtime_error(path.string() + ": cannot be read");
  }
  ShardFile file;
  file.path = path;
  std::string line;
  std::size_t number = 0;
  bool ended = false;
  bool have_shard = false;
  while (std::getline(in, line)) {
    ++number;
    LineReader r(path, number, line);
    if (number == 1) {
      if (line != kMagic) {
        r.fail("not a shard file (its first line must be '" + std::string(kMagic) + "')");
      }
      continue;
    }
    if (ended) {
      r.fail("a line after 'end'");
    }
    const std::string kind = r.word();
    if (kind == "campaign") {
      readCampaignLine(r, file.campaign);
    } else if (kind == "shard") {
      const std::optional<Shard> s = parseShard(r.word());
      if (!s) {
        r.fail("the shard must read K/N with 0 <= K < N");
      }
      file.shard = *s;
      have_shard = true;
    } else if (kind == "c") {
      SampleRuns runs;
      runs.sample.index = r.whole();
      r.expect("in");
      file.collision_inputs[runs.sample.index] = r.inputs("rec");
      runs.recovery = readOutcome(r);
      r.expect("base");
      runs.baseline = readOutcome(r);
      file.sweep.collisions.push_back(runs);
    } else if (kind == "f") {
      FreeAirRun run;
      run.sample.index = r.whole();
      r.expect("in");
      file.free_air_inputs[run.sample.index] = r.inputs("out");
      run.result = readFreeAir(r);
      file.sweep.free_air.push_back(run);
    } else if (kind == "end") {
      if (r.whole() != file.sweep.collisions.size() || r.whole() != file.sweep.free_air.size()) {
        r.fail("'end' counts other draws than the file holds");
      }
      ended = true;
    } else {
      r.fail("unknown line '" + kind + "'");
    }
  }
  if (!ended || !have_shard) {
    throw std::runtime_error(path.string() +
                             ": incomplete (no 'end' line): the shard did not finish");
  }
  return file;
}

SweepResult mergeShards(const std::vector<ShardFile>& shards) {
  if (shards.empty()) {
    throw std::runtime_error("no shard files");
  }
  const ShardFile& first = shards.front();
  std::map<std::size_t, const ShardFile*> by_index;
  for (const ShardFile& s : shards) {
    if (const std::string d = campaignDifference(first.campaign, s.campaign); !d.empty()) {
      throw std::runtime_error(s.path.string() + " is of another campaign than " +
                               first.path.string() + ": " + d);
    }
    if (s.shard.count != first.shard.count) {
      throw std::runtime_error(s.path.string() + " is shard " + shardName(s.shard) + ", " +
                               first.path.string() + " " + shardName(first.shard));
    }
    const auto [at, added] = by_index.emplace(s.shard.index, &s);
    if (!added) {
      throw std::runtime_error(at->second->path.string() + " and " + s.path.string() +
                               " are both shard " + shardName(s.shard));
    }
  }
  for (std::size_t k = 0; k < first.shard.count; ++k) {
    if (by_index.count(k) == 0) {
      throw std::runtime_error("shard " + std::to_string(k) + "/" +
                               std::to_string(first.shard.count) + " is missing");
    }
  }
  const Campaign& c = first.campaign;
  const EnvelopeRanges ranges = rangesOf(c);
  SweepResult merged;
  merged.collisions.resize(c.runs);
  merged.free_air.resize(c.free_air_runs);
  std::vector<bool> have_collision(c.runs, false);
  std::vector<bool> have_free_air(c.free_air_runs, false);
  for (const ShardFile& s : shards) {
    const auto take = [&](auto& into, std::vector<bool>& have, const auto& run, Stream stream,
                          const std::map<std::size_t, std::string>& read) {
      const std::size_t i = run.sample.index;
      if (i >= have.size() || !s.shard.owns(i) || have[i]) {
        throw std::runtime_error(s.path.string() + ": draw " + std::to_string(i) +
                                 " is not shard " + shardName(s.shard) + "'s, or is there twice");
      }
      auto entry = run;
      entry.sample = drawSample(c.seed, stream, i, ranges);
      if (inputsOf(entry.sample) != read.at(i)) {
        throw std::runtime_error(s.path.string() + ": draw " + std::to_string(i) +
                                 " was flown with other inputs than this build draws");
      }
      into[i] = entry;
      have[i] = true;
    };
    for (const SampleRuns& r : s.sweep.collisions) {
      take(merged.collisions, have_collision, r, Stream::kCollision, s.collision_inputs);
    }
    for (const FreeAirRun& r : s.sweep.free_air) {
      take(merged.free_air, have_free_air, r, Stream::kFreeAir, s.free_air_inputs);
    }
  }
  const auto gap = [](const std::vector<bool>& have) {
    return std::find(have.begin(), have.end(), false) - have.begin();
  };
  if (const auto i = gap(have_collision); i < static_cast<std::ptrdiff_t>(c.runs)) {
    throw std::runtime_error("collision draw " + std::to_string(i) + " is in no shard");
  }
  if (const auto i = gap(have_free_air); i < static_cast<std::ptrdiff_t>(c.free_air_runs)) {
    throw std::runtime_error("free-air draw " + std::to_string(i) + " is in no shard");
  }
  return merged;
}

}  // namespace qrecover::montecarlo
